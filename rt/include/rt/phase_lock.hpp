// PhaseLock: locks a periodic loop's deadlines to an external clock that sends one message per period
// (the robot of an FRI connection is the clock: it sends every send period and expects the answer
// before the next message). The loop wakes on its own absolute deadlines (PeriodicTimer); at each
// wake-up wait() looks for this period's message and says how to move the schedule:
//   - try_receive(now) is called at once; if nothing new is there yet, it is called again every
//     poll_step (absolute sleeps) until rx_window after the deadline;
//   - a message caught while polling arrived within poll_step of `now`: the next deadline should move
//     toward (arrival + guard), i.e. just after the robot's next send, by at most max_jump per cycle (a
//     single late send must not shift every later answer);
//   - a message already waiting at the wake-up arrived earlier by an unknown amount: the phase creeps
//     earlier by `creep` per cycle until a message is caught arriving again.
// correction_ns() is the shift for PeriodicTimer::shift() (0: none). Clock: see clock.hpp (a fake in
// tests). noexcept and allocation-free; try_receive must be too.
#pragma once

#include <cstdint>

#include "rt/clock.hpp"

namespace rt {

struct PhaseLockConfig {
  std::int64_t rx_window_ns = 500'000;  // how long after its deadline a cycle waits for the message
  std::int64_t poll_step_ns = 20'000;
  std::int64_t guard_ns = 30'000;       // wake this long after the expected arrival
  std::int64_t creep_ns = 10'000;
  std::int64_t max_jump_ns = 100'000;   // largest forward correction per cycle
};

template <class Clock = MonotonicClock>
class PhaseLock {
 public:
  explicit PhaseLock(const PhaseLockConfig& c = {}, Clock clock = Clock{}) noexcept : cfg_(c), clock_(clock) {}

  // Returns true when try_receive(now_ns) accepted this period's message (it returns true then).
  template <class TryReceive>
  bool wait(std::int64_t deadline_ns, TryReceive&& try_receive) noexcept {
    correction_ns_ = 0;
    std::int64_t now = clock_.now_ns();
    if (try_receive(now)) {
      correction_ns_ = -cfg_.creep_ns;  // it was waiting: wake a little earlier next time
      return true;
    }
    const std::int64_t end = deadline_ns + cfg_.rx_window_ns;
    while (now < end) {
      clock_.sleep_until_ns(now + cfg_.poll_step_ns < end ? now + cfg_.poll_step_ns : end);
      now = clock_.now_ns();
      if (try_receive(now)) {
        // Caught arriving within the last poll step: aim at (arrival + guard) one period later.
        const std::int64_t want = (now - deadline_ns) + cfg_.guard_ns - cfg_.poll_step_ns / 2;
        correction_ns_ = want < cfg_.max_jump_ns ? want : cfg_.max_jump_ns;
        return true;
      }
    }
    return false;
  }

  std::int64_t correction_ns() const noexcept { return correction_ns_; }
  const PhaseLockConfig& config() const noexcept { return cfg_; }

 private:
  PhaseLockConfig cfg_;
  Clock clock_;
  std::int64_t correction_ns_ = 0;
};

}  // namespace rt
