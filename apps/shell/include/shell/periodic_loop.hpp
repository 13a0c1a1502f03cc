// The loop of a program that keeps its own period (iiwa-robot-sim: the robot's send period;
// iiwa-drive-sim: the drives' tick): absolute deadlines (rt::PeriodicTimer), the loop monitor's
// resource counts, until the run length (max_cycles < 0: forever) or SIGINT/SIGTERM. cycle(timer) runs
// one cycle and waits for its deadline itself (timer.wait_next()), so a program can do work before it.
#pragma once

#include <cmath>
#include <loop/report.hpp>
#include <rt/periodic.hpp>

#include "shell/stop_signal.hpp"

namespace shell {

template <class Cycle>
loop::StopReason run_periodic(double rate_hz, long long max_cycles, loop::LoopMonitor& monitor, Cycle&& cycle) {
  const std::atomic<bool>& stop = install_stop_signals();
  rt::PeriodicTimer<> timer(std::llround(1e9 / rate_hz));
  monitor.begin();
  timer.start();
  for (long long n = 0; (max_cycles < 0 || n < max_cycles) && !stop.load(std::memory_order_relaxed); ++n) {
    monitor.at_cycle(n);
    cycle(timer);
  }
  monitor.end();
  return stop.load() ? loop::StopReason::Interrupted : loop::StopReason::Completed;
}

}  // namespace shell
