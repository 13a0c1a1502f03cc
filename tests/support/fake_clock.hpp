// A fake clock for the real-time pieces (rt/clock.hpp's Clock concept): time moves only when a test
// (or a sleep) moves it, so deadline, phase-lock and cycle logic is tested without timing.
#pragma once

#include <cstdint>

namespace testing_support {

struct FakeTime {
  std::int64_t now = 0;
  std::int64_t oversleep = 0;  // added to every wake-up (scheduling latency)
  int sleeps = 0;              // calls that actually had to wait (target in the future)
  std::int64_t last_target = -1;
};

struct FakeClock {
  FakeTime* t;
  std::int64_t now_ns() const noexcept { return t->now; }
  std::int64_t cpu_ns() const noexcept { return t->now; }
  int sleep_until_ns(std::int64_t target) const noexcept {
    t->last_target = target;
    if (target > t->now) {
      ++t->sleeps;
      t->now = target;
    }
    t->now += t->oversleep;
    return 0;
  }
};

}  // namespace testing_support
