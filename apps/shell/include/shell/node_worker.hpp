// The start-up of --threads 2: the solver's node worker (solver/node_worker.hpp) on a CPU other than the
// controller's (rt::second_cpu of the CPUs sched_getaffinity allows), with the program's real-time set-up
// applied ON the worker thread (rt::setup_realtime: pinned, SCHED_FIFO at --priority, its stack
// prefaulted; the process-wide steps are the controller's). Then the programs hand it to the MPC
// (control::MpcController::set_node_worker).
//
// No second allowed CPU, or --worker-cpu the controller's / not allowed: with --rt enforce the program
// refuses to start (exit 3, the message names the CPUs); with warn or off it prints a warning and runs one
// thread. The worker's own set-up failing follows --rt the same way (enforce: exit 3; warn: its failed
// steps are printed and it runs).
//
// Between ticks the worker sleeps until kWorkerWakeMarginNs before its next job is due (the last release
// + the control period; NodeWorker::set_idle_sleep): a SCHED_FIFO thread that never sleeps is throttled
// by the kernel's real-time budget (sched_rt_runtime_us; 50 ms of every second by default) and would
// miss a barrier every second. --worker-spin spins instead (for sched_rt_runtime_us = -1 and an isolated
// CPU); start-up then warns if the budget is on.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <solver/node_worker.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "shell/exit_code.hpp"
#include "shell/options.hpp"

namespace shell {

struct NodeWorkerStart {
  int threads_requested = 1;
  int threads = 1;       // what runs
  int cpu = -1;          // the worker's CPU
  bool spin = false;     // --worker-spin
  rt::RtSetupReport rt;  // the worker thread's set-up
  std::string warning;   // why one thread runs although two were asked
};

// Ok: the worker runs (threads 2) or one thread runs (threads 1, or the warning printed); RealtimeSetup:
// refused (the message printed). Call it after the controller thread's own real-time set-up (the worker
// is created by the controller's thread and takes its own scheduling).
inline constexpr std::int64_t kWorkerWakeMarginNs = 200'000;
// `allowed`: rt::allowed_cpus() read before the controller thread's real-time set-up pinned it.
ExitCode start_node_worker(const char* program, const RealtimeOptions& o, const std::vector<int>& allowed,
                           double period_s, solver::NodeWorker& worker, NodeWorkerStart& out);

// The report's `threads` section: requested, used, worker_cpu, warning, the worker's rt steps, jobs,
// misses (barriers missed), last_wake_us.
void node_worker_json(nlohmann::json& j, const NodeWorkerStart& s, const solver::NodeWorker& worker);

}  // namespace shell
