// Nanosecond clocks for the real-time loop: CLOCK_MONOTONIC (deadlines, wall durations) and
// CLOCK_THREAD_CPUTIME_ID (CPU time actually spent by the calling thread), plus the absolute,
// EINTR-safe sleep the periodic timer uses. Times are int64 ns so arithmetic is exact and signed
// (a latency or a slack can be negative); every function is a thin noexcept wrapper of a vDSO
// call or syscall: no allocation, no locks, callable from the loop.
#pragma once

#include <time.h>

#include <cerrno>
#include <cstdint>

namespace rt {

inline constexpr std::int64_t kNsPerUs = 1'000;
inline constexpr std::int64_t kNsPerSec = 1'000'000'000;

constexpr std::int64_t to_ns(const timespec& t) noexcept {
  return static_cast<std::int64_t>(t.tv_sec) * kNsPerSec + t.tv_nsec;
}

constexpr timespec to_timespec(std::int64_t ns) noexcept {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / kNsPerSec);
  t.tv_nsec = static_cast<long>(ns % kNsPerSec);
  if (t.tv_nsec < 0) {
    t.tv_nsec += kNsPerSec;
    t.tv_sec -= 1;
  }
  return t;
}

// CLOCK_MONOTONIC now, ns.
inline std::int64_t monotonic_ns() noexcept {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return to_ns(t);
}

// CPU time consumed by the calling thread, ns (excludes time preempted or asleep).
inline std::int64_t thread_cpu_ns() noexcept {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return to_ns(t);
}

// Sleeps until the absolute CLOCK_MONOTONIC time t_ns; restarts after signals (EINTR), so it
// never returns early. Returns 0 or the errno of clock_nanosleep (EINVAL for a bad time).
inline int sleep_until_monotonic_ns(std::int64_t t_ns) noexcept {
  const timespec t = to_timespec(t_ns);
  int rc;
  do {
    rc = ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
  } while (rc == EINTR);
  return rc;
}

// The clock the real-time pieces use in production. A Clock (what tests replace with a fake) has
//   std::int64_t now_ns() const noexcept;                 // CLOCK_MONOTONIC
//   int sleep_until_ns(std::int64_t t) const noexcept;    // absolute; 0 or errno, EINTR handled
//   std::int64_t cpu_ns() const noexcept;                 // CPU time of the calling thread
struct MonotonicClock {
  std::int64_t now_ns() const noexcept { return monotonic_ns(); }
  int sleep_until_ns(std::int64_t t_ns) const noexcept { return sleep_until_monotonic_ns(t_ns); }
  std::int64_t cpu_ns() const noexcept { return thread_cpu_ns(); }
};

// A clock that never sleeps: a loop on it runs its cycles back to back, as fast as they compute
// (soak tests, bring-up of a long run in seconds). now_ns() and cpu_ns() are the real clocks, so the
// cycle's compute and I/O times are measured; wake-up latencies and slack are meaningless (the
// deadlines run ahead of the real time).
struct UnpacedClock {
  std::int64_t now_ns() const noexcept { return monotonic_ns(); }
  int sleep_until_ns(std::int64_t) const noexcept { return 0; }
  std::int64_t cpu_ns() const noexcept { return thread_cpu_ns(); }
};

}  // namespace rt
