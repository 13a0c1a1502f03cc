// PeriodicTimer's deadline policy, driven by a fake clock: on-time wake-ups, a wake-up late by
// 2.5 periods (2 missed, next deadline on the start-aligned grid, no burst), an overrun in the
// work, the exact-one-period boundary; plus the real clock's EINTR-safe absolute sleep.
#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include "../support/fake_clock.hpp"
#include "rt/clock.hpp"
#include "rt/periodic.hpp"

namespace {

constexpr std::int64_t kP = 1'000'000;  // 1 ms

using testing_support::FakeClock;
using testing_support::FakeTime;

TEST(PeriodicTimer, OnTimeWakeupsFollowTheGrid) {
  FakeTime ft;
  ft.now = 5 * kP + 123;
  rt::PeriodicTimer<FakeClock> timer(kP, FakeClock{&ft});
  timer.start();
  for (int i = 1; i <= 5; ++i) {
    const rt::WakeResult w = timer.wait_next();
    EXPECT_EQ(w.deadline_ns, 5 * kP + 123 + i * kP);
    EXPECT_EQ(w.latency_ns, 0);
    EXPECT_EQ(w.missed, 0u);
    EXPECT_EQ(w.next_deadline_ns, w.deadline_ns + kP);
    EXPECT_EQ(w.sleep_error, 0);
  }
  EXPECT_EQ(timer.wakeups(), 5u);
  EXPECT_EQ(timer.missed_total(), 0u);
}

TEST(PeriodicTimer, LateByTwoAndAHalfPeriodsSkipsTwoAndStaysAligned) {
  FakeTime ft;
  rt::PeriodicTimer<FakeClock> timer(kP, FakeClock{&ft});
  timer.start_at(0);
  rt::WakeResult w = timer.wait_next();  // deadline 1P, on time
  ASSERT_EQ(w.latency_ns, 0);

  ft.oversleep = 5 * kP / 2;  // the next wake-up comes 2.5 periods late
  w = timer.wait_next();
  EXPECT_EQ(w.deadline_ns, 2 * kP);
  EXPECT_EQ(w.wake_ns, 2 * kP + 5 * kP / 2);
  EXPECT_EQ(w.latency_ns, 5 * kP / 2);
  EXPECT_EQ(w.missed, 2u);                  // deadlines 3P and 4P were never served
  EXPECT_EQ(w.next_deadline_ns, 5 * kP);    // the next multiple of P after now (4.5P)
  EXPECT_EQ((w.next_deadline_ns - timer.start_ns()) % kP, 0);

  ft.oversleep = 0;
  const int sleeps_before = ft.sleeps;
  w = timer.wait_next();  // no burst: it really sleeps until 5P
  EXPECT_EQ(ft.sleeps, sleeps_before + 1);
  EXPECT_EQ(w.deadline_ns, 5 * kP);
  EXPECT_EQ(w.latency_ns, 0);
  EXPECT_EQ(w.missed, 0u);
  EXPECT_EQ(timer.missed_total(), 2u);
  EXPECT_EQ(timer.wakeups(), 3u);
}

TEST(PeriodicTimer, OverrunningWorkCountsTheMissedPeriodsAtTheNextWakeup) {
  FakeTime ft;
  rt::PeriodicTimer<FakeClock> timer(kP, FakeClock{&ft});
  timer.start_at(0);
  rt::WakeResult w = timer.wait_next();  // wake at 1P
  ft.now += 5 * kP / 2;                  // the work takes 2.5 periods: ends at 3.5P
  w = timer.wait_next();                 // deadline 2P already passed: no sleep
  EXPECT_EQ(w.deadline_ns, 2 * kP);
  EXPECT_EQ(w.latency_ns, 3 * kP / 2);
  EXPECT_EQ(w.missed, 1u);  // 3P passed unserved; this wake-up serves 2P (late)
  EXPECT_EQ(w.next_deadline_ns, 4 * kP);
  w = timer.wait_next();
  EXPECT_EQ(w.deadline_ns, 4 * kP);
  EXPECT_EQ(w.latency_ns, 0);
}

TEST(PeriodicTimer, BoundaryExactlyOnePeriodLateIsOneMiss) {
  FakeTime ft;
  rt::PeriodicTimer<FakeClock> timer(kP, FakeClock{&ft});
  timer.start_at(0);
  ft.oversleep = kP - 1;
  rt::WakeResult w = timer.wait_next();
  EXPECT_EQ(w.missed, 0u);
  EXPECT_EQ(w.next_deadline_ns, 2 * kP);
  ft.oversleep = kP;
  w = timer.wait_next();
  EXPECT_EQ(w.latency_ns, kP);
  EXPECT_EQ(w.missed, 1u);
  EXPECT_EQ(w.next_deadline_ns, 4 * kP);
}

TEST(PeriodicTimer, InvalidPeriodDoesNotSleep) {
  FakeTime ft;
  rt::PeriodicTimer<FakeClock> timer(0, FakeClock{&ft});
  EXPECT_FALSE(timer.valid());
  timer.start_at(0);
  const rt::WakeResult w = timer.wait_next();
  EXPECT_NE(w.sleep_error, 0);
  EXPECT_EQ(ft.sleeps, 0);
}

std::atomic<int> g_signals{0};
void on_signal(int) { g_signals.fetch_add(1); }

TEST(MonotonicSleep, SignalsDoNotEndTheSleepEarly) {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sa.sa_flags = 0;  // no SA_RESTART: clock_nanosleep returns EINTR
  struct sigaction old {};
  ASSERT_EQ(::sigaction(SIGUSR1, &sa, &old), 0);
  const pthread_t self = ::pthread_self();
  const std::int64_t deadline = rt::monotonic_ns() + 60'000'000;  // 60 ms
  std::thread poker([&] {
    for (int i = 0; i < 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      ::pthread_kill(self, SIGUSR1);
    }
  });
  const int rc = rt::sleep_until_monotonic_ns(deadline);
  const std::int64_t woke = rt::monotonic_ns();
  poker.join();
  ::sigaction(SIGUSR1, &old, nullptr);
  EXPECT_EQ(rc, 0);
  EXPECT_GE(woke, deadline);
  EXPECT_GE(g_signals.load(), 1);
}

TEST(Clock, TimespecConversionsRoundTrip) {
  for (std::int64_t ns : {std::int64_t{0}, std::int64_t{1}, std::int64_t{999'999'999}, std::int64_t{1'000'000'000},
                          std::int64_t{123'456'789'012}, std::int64_t{-1}}) {
    const timespec t = rt::to_timespec(ns);
    EXPECT_GE(t.tv_nsec, 0);
    EXPECT_LT(t.tv_nsec, 1'000'000'000);
    EXPECT_EQ(rt::to_ns(t), ns);
  }
}

}  // namespace
