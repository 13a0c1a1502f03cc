// PeriodicTimer: a fixed-rate loop on absolute CLOCK_MONOTONIC deadlines (clock_nanosleep with
// TIMER_ABSTIME, so the period never drifts with the time spent working or waking up).
//
// Deadlines are start + n * period. wait_next() sleeps until the current deadline and reports
// how late the thread woke (latency = now - deadline, >= 0 on a real clock) and how many periods
// were missed. Deadline policy: a missed period is counted and SKIPPED, never caught up. If the
// wake-up is late by L >= one period, floor(L / period) deadlines have already passed without
// being served; they are counted as missed and the next deadline becomes the first multiple of
// the period (from the start) after now. A late loop therefore never runs a burst of
// back-to-back cycles to "catch up", which would feed the robot stale-then-bunched commands.
// Example: late by 2.5 periods -> missed = 2, next deadline = start + (n + 3) * period.
//
// The clock is a template parameter so tests can drive the policy with a fake clock. A Clock
// has:   std::int64_t now_ns() const noexcept;
//        int sleep_until_ns(std::int64_t t) const noexcept;   // 0 or errno, EINTR handled
// wait_next() is noexcept, allocation-free and returns a status instead of throwing.
#pragma once

#include <cerrno>
#include <cstdint>

#include "rt/clock.hpp"

namespace rt {

struct WakeResult {
  std::int64_t latency_ns = 0;        // now - deadline at wake-up (cyclictest's "latency")
  std::uint64_t missed = 0;           // periods skipped since the previous wake-up
  std::int64_t deadline_ns = 0;       // the deadline this wake-up served
  std::int64_t wake_ns = 0;           // clock time read right after waking
  std::int64_t next_deadline_ns = 0;  // the deadline the next wait_next() sleeps to
  int sleep_error = 0;                // errno of the sleep (0 = ok); the timing is still valid
};

template <class Clock = MonotonicClock>
class PeriodicTimer {
 public:
  // period_ns must be > 0 (checked by valid(); a timer with a bad period does not sleep).
  explicit PeriodicTimer(std::int64_t period_ns, Clock clock = Clock{}) noexcept
      : clock_(clock), period_ns_(period_ns) {}

  bool valid() const noexcept { return period_ns_ > 0; }

  // Starts the schedule: first deadline = start_ns + period (start_ns defaults to now).
  void start() noexcept { start_at(clock_.now_ns()); }
  void start_at(std::int64_t start_ns) noexcept {
    start_ns_ = start_ns;
    next_deadline_ns_ = start_ns + period_ns_;
    wakeups_ = 0;
    missed_total_ = 0;
  }

  // Sleeps until the next deadline, then applies the skip policy. Call start() first.
  WakeResult wait_next() noexcept {
    WakeResult r;
    r.deadline_ns = next_deadline_ns_;
    if (period_ns_ <= 0) {
      r.sleep_error = EINVAL;
      r.wake_ns = clock_.now_ns();
      r.next_deadline_ns = r.deadline_ns;
      return r;
    }
    r.sleep_error = clock_.sleep_until_ns(next_deadline_ns_);
    r.wake_ns = clock_.now_ns();
    r.latency_ns = r.wake_ns - r.deadline_ns;
    const std::int64_t late_periods = r.latency_ns > 0 ? r.latency_ns / period_ns_ : 0;
    r.missed = static_cast<std::uint64_t>(late_periods);
    next_deadline_ns_ = r.deadline_ns + (late_periods + 1) * period_ns_;
    r.next_deadline_ns = next_deadline_ns_;
    ++wakeups_;
    missed_total_ += r.missed;
    return r;
  }

  // Moves the schedule by delta_ns (phase lock to an external clock, e.g. the robot's send times):
  // the next deadline and every later one shift; still absolute deadlines, no drift.
  void shift(std::int64_t delta_ns) noexcept {
    start_ns_ += delta_ns;
    next_deadline_ns_ += delta_ns;
  }

  std::int64_t period_ns() const noexcept { return period_ns_; }
  std::int64_t start_ns() const noexcept { return start_ns_; }
  std::int64_t next_deadline_ns() const noexcept { return next_deadline_ns_; }
  std::uint64_t wakeups() const noexcept { return wakeups_; }
  std::uint64_t missed_total() const noexcept { return missed_total_; }
  const Clock& clock() const noexcept { return clock_; }

 private:
  Clock clock_;
  std::int64_t period_ns_;
  std::int64_t start_ns_ = 0;
  std::int64_t next_deadline_ns_ = 0;
  std::uint64_t wakeups_ = 0;
  std::uint64_t missed_total_ = 0;
};

}  // namespace rt
