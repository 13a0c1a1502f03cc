// RobotSession (robot side, for iiwa-robot-sim): the session state machine, quality from reply
// loss and latency, command validation and the timeout -> safe hold rule. Driven by the real
// ClientSession through the in-memory loop (loop.hpp) with simulated time.
#include <gtest/gtest.h>

#include <vector>

#include "alloc_counter.hpp"
#include "fri/robot_session.hpp"
#include "loop.hpp"
#include "wire.hpp"

using namespace fri;
using fri_test::Loop;

TEST(FriRobotSession, WalksIdleToCommandingActive) {
  Loop l;
  EXPECT_EQ(l.robot.state(), SessionState::Idle);
  l.cycle();
  EXPECT_EQ(l.robot.state(), SessionState::Idle);  // nothing happens before start()
  l.robot.start();
  std::vector<SessionState> seen{SessionState::Idle, l.robot.state()};
  std::vector<Quality> quality_at_change;
  for (int i = 0; i < 300 && l.robot.state() != SessionState::CommandingActive; ++i) {
    l.cycle();
    if (l.robot.state() != SessionState::CommandingActive) {
      ASSERT_EQ(l.robot.torque_command(), nullptr);
    }
    if (l.robot.state() != seen.back()) {
      seen.push_back(l.robot.state());
      quality_at_change.push_back(l.robot.quality());
    }
  }
  const std::vector<SessionState> expected{SessionState::Idle, SessionState::MonitoringWait,
                                           SessionState::MonitoringReady, SessionState::CommandingWait,
                                           SessionState::CommandingActive};
  ASSERT_EQ(seen, expected);
  EXPECT_GE(quality_at_change[0], Quality::Good);  // READY needs GOOD
  EXPECT_FALSE(l.robot.safe_hold());

  // The message of the cycle that entered ACTIVE says so; the client commanded torque at once.
  EXPECT_TRUE(l.client.may_command());
  ASSERT_NE(l.robot.torque_command(), nullptr);
  EXPECT_EQ(*l.robot.torque_command(), l.tau);
  l.tau[0] = 9.0;
  l.cycle();
  EXPECT_EQ((*l.robot.torque_command())[0], 9.0);  // the latest command is applied
  EXPECT_EQ(l.robot.counters().timeouts, 0u);
  EXPECT_EQ(l.robot.counters().safe_hold_entered, 0u);
  EXPECT_EQ(l.client.counters().lost, 0u);
  EXPECT_EQ(l.client.counters().malformed, 0u);
}

TEST(FriRobotSession, QualityNeedsAFullWindowOfReplies) {
  RobotConfig rc;
  rc.quality_window = 100;
  Loop l(rc);
  l.robot.start();
  l.cycle();  // first message: nothing to evaluate yet
  std::vector<Quality> q;
  for (int i = 1; i <= 100; ++i) {
    l.cycle();
    q.push_back(l.robot.quality());
  }
  // Cycle i closes i good cycles: bad = 100 - i. FAIR at <= 15 % bad, GOOD <= 5 %, EXCELLENT <= 1 %.
  EXPECT_EQ(q[84 - 1], Quality::Poor);       // 16 bad
  EXPECT_EQ(q[85 - 1], Quality::Fair);       // 15 bad
  EXPECT_EQ(q[94 - 1], Quality::Fair);       // 6 bad
  EXPECT_EQ(q[95 - 1], Quality::Good);       // 5 bad
  EXPECT_EQ(q[99 - 1], Quality::Excellent);  // 1 bad
  EXPECT_EQ(q[100 - 1], Quality::Excellent);
}

TEST(FriRobotSession, QualityDegradesWithLossAndLatency) {
  Loop l;
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  for (int i = 0; i < 150; ++i) l.cycle();
  EXPECT_EQ(l.robot.quality(), Quality::Excellent);

  // 10 % loss (never 5 in a row: no timeout): FAIR, still commanding.
  for (int i = 0; i < 200; ++i) l.cycle(i % 10 == 0 ? Loop::Reply::None : Loop::Reply::Auto);
  EXPECT_EQ(l.robot.quality(), Quality::Fair);
  EXPECT_EQ(l.robot.state(), SessionState::CommandingActive);

  // Replies arriving 0.9 ms after their message (late limit 0.8 ms) count as bad too: POOR -> drop.
  for (int i = 0; i < 100 && l.robot.state() == SessionState::CommandingActive; ++i)
    l.cycle(Loop::Reply::Auto, 900'000);
  EXPECT_EQ(l.robot.state(), SessionState::MonitoringWait);
  EXPECT_EQ(l.robot.quality(), Quality::Poor);
  EXPECT_EQ(l.robot.counters().quality_drops, 1u);
  EXPECT_EQ(l.robot.counters().timeouts, 0u);
  EXPECT_TRUE(l.robot.safe_hold());
  EXPECT_EQ(l.robot.torque_command(), nullptr);
  EXPECT_EQ(l.robot.counters().safe_hold_entered, 1u);

  // Monitoring continues and recovers to READY, but commanding needs a new request.
  ASSERT_GT(l.run_until(SessionState::MonitoringReady, 200), 0);
  for (int i = 0; i < 50; ++i) l.cycle();
  EXPECT_EQ(l.robot.state(), SessionState::MonitoringReady);
  EXPECT_TRUE(l.robot.safe_hold());
  l.robot.request_commanding(true);
  ASSERT_GT(l.run_until(SessionState::CommandingActive, 50), 0);
  EXPECT_FALSE(l.robot.safe_hold());
}

TEST(FriRobotSession, CommandTimeoutEntersSafeHold) {
  RobotConfig rc;
  rc.timeout_cycles = 5;
  Loop l(rc);
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  l.cycle();
  ASSERT_NE(l.robot.torque_command(), nullptr);

  // Until 5 silent cycles are closed the latest torque is still applied. (The i-th unanswered
  // cycle is closed by the build_monitoring of the next one.)
  for (int i = 1; i <= 5; ++i) {
    l.cycle(Loop::Reply::None);
    ASSERT_EQ(l.robot.state(), SessionState::CommandingActive) << i;
    ASSERT_NE(l.robot.torque_command(), nullptr) << i;
  }
  l.cycle(Loop::Reply::None);  // closes the 5th silent cycle
  EXPECT_EQ(l.robot.state(), SessionState::MonitoringWait);
  EXPECT_TRUE(l.robot.safe_hold());
  EXPECT_EQ(l.robot.torque_command(), nullptr);  // never an old torque
  EXPECT_EQ(l.robot.counters().timeouts, 1u);
  EXPECT_EQ(l.robot.counters().safe_hold_entered, 1u);

  // A torque command arriving now is accepted as a message but not applied.
  l.cycle();
  EXPECT_EQ(l.robot.torque_command(), nullptr);
}

TEST(FriRobotSession, RepliesWithoutTorqueAlsoTimeOut) {
  Loop l;
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  l.cycle();
  for (int i = 0; i < 6; ++i) l.cycle(Loop::Reply::NoTorque);  // the client answers, but no torque
  EXPECT_EQ(l.robot.state(), SessionState::MonitoringWait);
  EXPECT_EQ(l.robot.quality(), Quality::Excellent);  // the connection itself is fine
  EXPECT_EQ(l.robot.counters().timeouts, 1u);
  EXPECT_TRUE(l.robot.safe_hold());
}

TEST(FriRobotSession, StopWhileCommandingIsASafeHold) {
  Loop l;
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  l.robot.stop();
  EXPECT_EQ(l.robot.state(), SessionState::Idle);
  EXPECT_TRUE(l.robot.safe_hold());
  EXPECT_EQ(l.robot.torque_command(), nullptr);
}

TEST(FriRobotSession, CommandValidation) {
  Loop l;
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  std::size_t len = 0;
  std::array<std::uint8_t, kMaxDatagramSize> out{};
  ASSERT_EQ(l.robot.build_monitoring(l.meas, l.now += Loop::kMs, out, len), EncodeStatus::Ok);
  const std::uint32_t seq = l.robot.sequence();

  auto send = [&](CommandData c, const Peer& from) {
    std::size_t n = 0;
    EXPECT_EQ(encode_command(c, out, n), EncodeStatus::Ok);
    return l.robot.on_command(std::span(out.data(), n), from, l.now);
  };
  CommandData c;
  c.sequence = 1000;
  c.reflected_sequence = seq;
  c.has_joint_position = c.has_torque = true;
  c.joint_position = l.meas.measured_joint_position;
  c.joint_torque = l.tau;

  EXPECT_EQ(send(c, l.robot_peer), CommandResult::Foreign);  // not the client's address
  EXPECT_EQ(l.robot.counters().foreign, 1u);

  CommandData stale = c;
  stale.reflected_sequence = seq - 4;  // reflect_window 4: seq-3 .. seq
  EXPECT_EQ(send(stale, l.client_peer), CommandResult::RejectedSequence);
  stale.reflected_sequence = seq + 1;  // a message never sent
  EXPECT_EQ(send(stale, l.client_peer), CommandResult::RejectedSequence);
  EXPECT_EQ(l.robot.counters().rejected_sequence, 2u);

  CommandData far = c;
  far.joint_position[4] += 0.06;  // tolerance 0.05 rad
  EXPECT_EQ(send(far, l.client_peer), CommandResult::RejectedPosition);
  CommandData no_position;
  no_position.sequence = 1001;
  no_position.reflected_sequence = seq;  // header only is not enough while commanding
  EXPECT_EQ(send(no_position, l.client_peer), CommandResult::RejectedPosition);
  EXPECT_EQ(l.robot.counters().rejected_position, 2u);

  const std::vector<std::uint8_t> garbage{0x0a, 0x05, 0x01};
  EXPECT_EQ(l.robot.on_command(garbage, l.client_peer, l.now), CommandResult::Malformed);
  fri_test::CmdSpec torque_without_position;
  torque_without_position.n_position = -1;
  torque_without_position.refl = seq;
  EXPECT_EQ(l.robot.on_command(fri_test::command(torque_without_position).b, l.client_peer, l.now),
            CommandResult::Malformed);
  EXPECT_EQ(l.robot.counters().malformed, 2u);
  EXPECT_EQ(l.robot.counters().malformed_by_reason[static_cast<std::size_t>(DecodeStatus::MissingField)], 1u);

  CommandData older = c;
  older.reflected_sequence = seq - 3;  // still inside the window
  older.joint_position[4] += 0.04;
  const std::uint64_t before = l.robot.counters().commands_received;
  EXPECT_EQ(send(older, l.client_peer), CommandResult::Accepted);
  EXPECT_EQ(send(older, l.client_peer), CommandResult::Duplicate);
  EXPECT_EQ(l.robot.counters().commands_received, before + 1);
  ASSERT_NE(l.robot.torque_command(), nullptr);
  EXPECT_EQ(*l.robot.torque_command(), l.tau);
}

TEST(FriRobotSession, NoHeapAllocation) {
  Loop l;
  l.robot.start();
  int active = 0;
  const auto n = testing_support::allocations_during([&] {
    for (int i = 0; i < 400; ++i) {
      l.cycle(i % 50 == 7 ? Loop::Reply::None : Loop::Reply::Auto);
      active += l.robot.state() == SessionState::CommandingActive;
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_GT(active, 100);
}
