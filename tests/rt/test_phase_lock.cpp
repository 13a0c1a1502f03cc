// PhaseLock on a fake clock: a message already waiting creeps the phase earlier; a message caught
// while polling moves the schedule toward just after its arrival, by at most max_jump per cycle; no
// message within the window reports none after polling the whole window at poll_step.
#include <gtest/gtest.h>

#include <vector>

#include "../support/fake_clock.hpp"
#include "rt/phase_lock.hpp"

namespace {

using testing_support::FakeClock;
using testing_support::FakeTime;

rt::PhaseLockConfig config() {
  rt::PhaseLockConfig c;
  c.rx_window_ns = 500'000;
  c.poll_step_ns = 20'000;
  c.guard_ns = 30'000;
  c.creep_ns = 10'000;
  c.max_jump_ns = 100'000;
  return c;
}

TEST(PhaseLock, AMessageWaitingAtTheWakeUpCreepsThePhaseEarlier) {
  FakeTime ft;
  ft.now = 1'000'000;
  rt::PhaseLock<FakeClock> lock(config(), FakeClock{&ft});
  int calls = 0;
  EXPECT_TRUE(lock.wait(1'000'000, [&](std::int64_t) { return ++calls == 1; }));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(lock.correction_ns(), -10'000);
  EXPECT_EQ(ft.sleeps, 0);
}

TEST(PhaseLock, AMessageCaughtWhilePollingMovesTheScheduleTowardItsArrival) {
  FakeTime ft;
  const std::int64_t deadline = 5'000'000;
  ft.now = deadline;
  rt::PhaseLock<FakeClock> lock(config(), FakeClock{&ft});
  const std::int64_t arrival = deadline + 45'000;  // the robot's message arrives 45 us after our wake-up
  std::vector<std::int64_t> polls;
  EXPECT_TRUE(lock.wait(deadline, [&](std::int64_t now) {
    polls.push_back(now);
    return now >= arrival;
  }));
  ASSERT_EQ(polls.size(), 4u);  // at 0, 20, 40, 60 us
  EXPECT_EQ(polls.back(), deadline + 60'000);
  // (now - deadline) + guard - poll_step/2 = 60 + 30 - 10 us
  EXPECT_EQ(lock.correction_ns(), 80'000);
}

TEST(PhaseLock, TheForwardCorrectionIsCappedAtMaxJump) {
  FakeTime ft;
  ft.now = 0;
  rt::PhaseLock<FakeClock> lock(config(), FakeClock{&ft});
  EXPECT_TRUE(lock.wait(0, [&](std::int64_t now) { return now >= 300'000; }));
  EXPECT_EQ(lock.correction_ns(), 100'000);
}

TEST(PhaseLock, NoMessageWithinTheWindowPollsItWholeAndReportsNone) {
  FakeTime ft;
  ft.now = 2'000'000;
  rt::PhaseLock<FakeClock> lock(config(), FakeClock{&ft});
  int calls = 0;
  EXPECT_FALSE(lock.wait(2'000'000, [&](std::int64_t) {
    ++calls;
    return false;
  }));
  EXPECT_EQ(calls, 1 + 25);  // at once, then every 20 us up to the 500 us window
  EXPECT_EQ(ft.now, 2'500'000);
  EXPECT_EQ(lock.correction_ns(), 0);
  // A late wake-up already past the window: one look, no polling.
  ft.now = 9'000'000;
  calls = 0;
  EXPECT_FALSE(lock.wait(8'000'000, [&](std::int64_t) { return ++calls > 5; }));
  EXPECT_EQ(calls, 1);
}

}  // namespace
