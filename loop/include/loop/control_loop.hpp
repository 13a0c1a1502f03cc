// The control loop: ControlCycle (cycle.hpp) on absolute deadlines (rt::PeriodicTimer), until the
// cycle count is reached, a stop is requested (signal) or the link stays lost longer than the lost
// timeout. Per cycle: wait for the deadline, run the cycle, record its statistics, shift the schedule
// by the transport's phase correction, hand the record to `on_cycle` (the program's log ring and task
// metrics; must be noexcept and allocation-free). Deadline policy: the timer's (a missed period is
// counted and skipped, never caught up). The Clock is the timer's (a fake one in tests); N the arm's joint count.
#pragma once

#include <atomic>
#include <cstdint>
#include <rt/cycle_stats.hpp>
#include <rt/periodic.hpp>

#include "loop/cycle.hpp"
#include "loop/report.hpp"

namespace loop {

struct LoopOptions {
  long long max_cycles = 0;
  std::int64_t lost_timeout_ns = 1'000'000'000;  // end the run after the link was lost this long
  const std::atomic<bool>* stop = nullptr;        // set by a signal handler
};

template <int N, class Clock, class OnCycle>
StopReason run_control_loop(generic::ControlCycle<N, Clock>& cycle, rt::PeriodicTimer<Clock>& timer, rt::CycleStats& stats,
                           LoopMonitor& monitor, const LoopOptions& o, OnCycle&& on_cycle) noexcept {
  const Clock& clock = timer.clock();
  std::int64_t last_rx_ns = clock.now_ns();
  StopReason status = StopReason::Completed;
  monitor.begin();
  timer.start();
  for (long long n = 0; n < o.max_cycles; ++n) {
    if (o.stop != nullptr && o.stop->load(std::memory_order_relaxed)) {
      status = StopReason::Interrupted;
      break;
    }
    monitor.at_cycle(n);
    const rt::WakeResult w = timer.wait_next();
    const generic::CycleRecord<N>& r = cycle.run(w);
    stats.record(r.sample);
    if (r.phase_shift_ns != 0) timer.shift(r.phase_shift_ns);
    on_cycle(r);
    if (r.rx == RxStatus::Fresh) {
      last_rx_ns = clock.now_ns();
    } else if (r.rx == RxStatus::Lost && clock.now_ns() - last_rx_ns > o.lost_timeout_ns) {
      status = StopReason::ConnectionLost;
      break;
    }
  }
  monitor.end();
  return status;
}

}  // namespace loop
