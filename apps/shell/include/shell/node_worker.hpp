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
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <solver/node_worker.hpp>
#include <string>

#include "shell/exit_code.hpp"
#include "shell/options.hpp"

namespace shell {

struct NodeWorkerStart {
  int threads_requested = 1;
  int threads = 1;       // what runs
  int cpu = -1;          // the worker's CPU
  rt::RtSetupReport rt;  // the worker thread's set-up
  std::string warning;   // why one thread runs although two were asked
};

// Ok: the worker runs (threads 2) or one thread runs (threads 1, or the warning printed); RealtimeSetup:
// refused (the message printed). Call it after the controller thread's own real-time set-up.
ExitCode start_node_worker(const char* program, const RealtimeOptions& o, solver::NodeWorker& worker,
                           NodeWorkerStart& out);

// The report's `threads` section: requested, used, worker_cpu, warning, the worker's rt steps, jobs,
// misses (barriers missed), last_wake_us.
void node_worker_json(nlohmann::json& j, const NodeWorkerStart& s, const solver::NodeWorker& worker);

}  // namespace shell
