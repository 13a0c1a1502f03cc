#include "shell/node_worker.hpp"

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <rt/cpu_set.hpp>
#include <rt/setup_json.hpp>

namespace shell {

namespace {

constexpr std::size_t kWorkerStackPrefault = 64 * 1024;

// The worker thread's share of the real-time set-up: its affinity, SCHED_FIFO and stack.
rt::RtConfig worker_config(const RealtimeOptions& o, int cpu) {
  rt::RtConfig c = o.config();
  c.cpu = cpu;
  c.lock_memory = false;
  c.prefault_stack_bytes = kWorkerStackPrefault;
  c.prefault_heap_bytes = 0;
  c.dma_latency = false;
  return c;
}

// The kernel's real-time budget is on (sched_rt_runtime_us is not -1).
bool rt_budget_on() {
  std::ifstream f("/proc/sys/kernel/sched_rt_runtime_us");
  long us = 0;
  return (f >> us) && us != -1;
}

ExitCode one_thread(const char* program, const RealtimeOptions& o, NodeWorkerStart& out, const std::string& why) {
  if (o.config().mode == rt::RtMode::Enforce) {
    std::cerr << program << ": --threads 2 refused (--rt enforce): " << why << "\n";
    return ExitCode::RealtimeSetup;
  }
  out.warning = why;
  std::cerr << program << ": warning: --threads 2: " << why << "; running one thread\n";
  return ExitCode::Ok;
}

}  // namespace

ExitCode start_node_worker(const char* program, const RealtimeOptions& o, const std::vector<int>& allowed,
                           double period_s, solver::NodeWorker& worker, NodeWorkerStart& out) {
  out = NodeWorkerStart{};
  out.threads_requested = o.threads;
  if (o.threads != 2) return ExitCode::Ok;
  std::string why = "sched_getaffinity failed";
  if (allowed.empty()) return one_thread(program, o, out, why);
  const int cpu = rt::second_cpu(allowed, o.cpu, o.worker_cpu, why);
  if (cpu < 0) return one_thread(program, o, out, why);
  const rt::RtConfig cfg = worker_config(o, cpu);
  rt::RtSetupReport& rep = out.rt;
  const bool started = worker.start(
      [&](std::string& error) {
        rep = rt::setup_realtime(cfg);
        if (rep.must_abort()) error = "the node worker's real-time set-up failed (mode enforce): " + rep.error;
        return !rep.must_abort();
      },
      why);
  if (!started) {
    std::cerr << program << ": " << why << "\n";
    return ExitCode::RealtimeSetup;
  }
  for (const std::string& line : rt::failure_lines(rep)) std::cerr << program << ": node worker: " << line << "\n";
  if (o.worker_spin || period_s <= 0.0) {
    if (rt_budget_on())
      std::cerr << program << ": warning: the node worker spins between ticks (--worker-spin, or several iterations "
                << "per tick) and sched_rt_runtime_us is not -1: the kernel throttles it every second (its ticks are cut)\n";
  } else {
    worker.set_idle_sleep(std::llround(period_s * 1e9), kWorkerWakeMarginNs);
  }
  out.threads = 2;
  out.cpu = cpu;
  out.spin = o.worker_spin || period_s <= 0.0;
  return ExitCode::Ok;
}

void node_worker_json(nlohmann::json& j, const NodeWorkerStart& s, const solver::NodeWorker& worker) {
  j = {{"requested", s.threads_requested}, {"used", s.threads}};
  if (!s.warning.empty()) j["warning"] = s.warning;
  if (s.threads < 2) return;
  j["worker_cpu"] = s.cpu;
  j["worker_rt"] = s.rt;
  j["jobs"] = worker.jobs();
  j["misses"] = worker.misses();
  j["last_wake_us"] = 1e-3 * static_cast<double>(worker.last_wake_ns());
  j["worker_spin"] = s.spin;
}

}  // namespace shell
