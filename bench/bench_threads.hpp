// The node worker of the benchmarks' two-thread variants (FddpSolver::set_node_worker): pinned to a CPU
// other than the one the benchmark runs on (any configured CPU: `taskset -c 1 iiwa-bench` keeps CPU 0
// free for it), SCHED_FIFO at the benchmark thread's priority under `chrt -f`, else at 80 (the programs'
// default --priority; SCHED_OTHER without the privilege), applied on the worker thread by rt::setup_realtime as the programs do. The worker's
// wake-up latency (release to start of its job) is collected per job into wake_ns.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <cstdint>
#include <rt/cpu_set.hpp>
#include <rt/setup.hpp>
#include <solver/node_worker.hpp>
#include <string>
#include <vector>

namespace bench {

struct BenchWorker {
  solver::NodeWorker worker;
  std::vector<std::int64_t> wake_ns;
  std::uint64_t seen_jobs = 0;
  int cpu = -1;

  // false (why set) when there is no second CPU or the set-up failed.
  bool start(std::string& why) {
    std::vector<int> all;
    for (int c = 0; c < rt::cpu_count(); ++c) all.push_back(c);
    cpu = rt::second_cpu(all, sched_getcpu(), -1, why);
    if (cpu < 0) return false;
    int policy = SCHED_OTHER;
    sched_param sp{};
    pthread_getschedparam(pthread_self(), &policy, &sp);
    rt::RtConfig c;
    c.mode = rt::RtMode::Warn;  // without the privilege: pinned, SCHED_OTHER
    c.cpu = cpu;
    c.priority = policy == SCHED_FIFO ? sp.sched_priority : 80;
    c.lock_memory = false;
    c.prefault_stack_bytes = 64 * 1024;
    c.prefault_heap_bytes = 0;
    c.dma_latency = false;
    wake_ns.reserve(1 << 20);
    return worker.start(
        [c](std::string&) {
          rt::setup_realtime(c);
          return true;
        },
        why);
  }
  // After a tick (untimed): a worker that missed its barrier and still runs is waited for here, so that
  // the next ticks are not refused one after the other (back-to-back ticks would count thousands of
  // refused 0.1 us ticks during one stall; a 1 kHz loop cuts the ticks of the stall). Counted.
  std::uint64_t busy_waits = 0;
  bool busy() const noexcept { return !worker.idle(); }
  void wait_idle() {
    ++busy_waits;
    while (!worker.idle()) {
    }
  }
  // After a tick: the wake-up of the job it released, if any.
  void collect() {
    if (worker.jobs() == seen_jobs) return;
    seen_jobs = worker.jobs();
    if (wake_ns.size() < wake_ns.capacity()) wake_ns.push_back(worker.last_wake_ns());
  }
};

}  // namespace bench
