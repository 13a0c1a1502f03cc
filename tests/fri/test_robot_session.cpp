// RobotSession (robot side, for iiwa-robot-sim): the session state machine, quality from reply
// loss and latency, what is checked in which state and client command mode, the timeout -> safe
// hold rule, robot info and IO values as KUKA's controller sends them. Driven by the real
// ClientSession through the in-memory loop (loop.hpp) with simulated time.
#include <gtest/gtest.h>

#include <vector>

#include "alloc_counter.hpp"
#include "compare.hpp"
#include "fri/robot_session.hpp"
#include "loop.hpp"
#include "wire.hpp"

using namespace fri;
using fri_test::Loop;

namespace {

struct ModeCase {
  Version version;
  ClientCommandMode mode;
};
std::vector<ModeCase> mode_cases() {
  std::vector<ModeCase> c;
  for (Version v : kAllVersions)
    for (ClientCommandMode m : {ClientCommandMode::Torque, ClientCommandMode::JointPosition}) c.push_back({v, m});
  return c;
}
std::string mode_case_name(const ::testing::TestParamInfo<ModeCase>& i) {
  return fri_test::version_name(i.param.version) +
         (i.param.mode == ClientCommandMode::Torque ? "_torque" : "_position");
}

struct RobotModes : ::testing::TestWithParam<ModeCase> {};

// A command built by hand (our encoder) reflecting the robot's latest message.
struct Sender {
  Loop& l;
  std::uint32_t seq = 5000;
  std::array<std::uint8_t, kMaxDatagramSize> out{};
  CommandResult send(CommandData c) {
    c.sequence = ++seq;
    c.reflected_sequence = l.robot.sequence();
    std::size_t n = 0;
    EXPECT_EQ(encode_command(l.robot.version(), c, out, n), EncodeStatus::Ok);
    return l.robot.on_command(std::span(out.data(), n), l.client_peer, l.now);
  }
  CommandResult send_bytes(const std::vector<std::uint8_t>& b) { return l.robot.on_command(b, l.client_peer, l.now); }
  void next_cycle() {
    std::size_t n = 0;
    ASSERT_EQ(l.robot.build_monitoring(l.meas, l.now += Loop::kMs, out, n), EncodeStatus::Ok);
  }
};

CommandData position_command(const JointArray& q) {
  CommandData c;
  c.has_joint_position = true;
  c.joint_position = q;
  return c;
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(VersionsAndModes, RobotModes, ::testing::ValuesIn(mode_cases()), mode_case_name);

TEST_P(RobotModes, WalksIdleToCommandingActive) {
  Loop l(fri_test::robot_config(GetParam().version, GetParam().mode));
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
      ASSERT_EQ(l.robot.position_command(), nullptr);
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

  // The message of the cycle that entered ACTIVE says so; the client commanded at once, in the mode asked.
  EXPECT_TRUE(l.client.may_command());
  EXPECT_EQ(l.client.command_mode(), GetParam().mode);
  if (GetParam().mode == ClientCommandMode::Torque) {
    ASSERT_NE(l.robot.torque_command(), nullptr);
    EXPECT_EQ(*l.robot.torque_command(), l.tau);
    EXPECT_EQ(l.robot.position_command(), nullptr);
    l.tau[0] = 9.0;
    l.cycle();
    EXPECT_EQ((*l.robot.torque_command())[0], 9.0);  // the latest command is applied
  } else {
    ASSERT_NE(l.robot.position_command(), nullptr);
    EXPECT_EQ(*l.robot.position_command(), l.meas.ipo_joint_position);
    EXPECT_EQ(l.robot.torque_command(), nullptr);
  }
  const auto& k = l.robot.counters();
  EXPECT_EQ(k.timeouts + k.safe_hold_entered + k.malformed + k.rejected_position + k.rejected_mode + k.rejected_sequence, 0u);
  EXPECT_EQ(l.client.counters().lost + l.client.counters().malformed, 0u);
}

TEST(FriRobotSession, QualityNeedsAFullWindowOfReplies) {
  RobotSessionConfig rc;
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
  RobotSessionConfig rc;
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
  for (int i = 0; i < 6; ++i) l.cycle(Loop::Reply::NoCommand);  // the client answers, but no torque
  EXPECT_EQ(l.robot.state(), SessionState::MonitoringWait);
  EXPECT_EQ(l.robot.quality(), Quality::Excellent);  // the connection itself is fine
  EXPECT_EQ(l.robot.counters().timeouts, 1u);
  EXPECT_EQ(l.robot.counters().incomplete, 5u);  // the 6th reply came after the timeout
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

// The robot's safety controller stops the arm: the session leaves COMMANDING_ACTIVE at once (safe
// hold), robot info reports the safety state to the client (which then may not command), the robot
// requests commanding again (as iiwa-robot-sim's rearm does) but the session does not enter
// COMMANDING_WAIT until the stop is cleared; the last command decoded is what the client sent.
TEST(FriRobotSession, SafetyStopEndsCommandingUntilCleared) {
  Loop l;
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  l.cycle();
  ASSERT_NE(l.robot.last_decoded(), nullptr);
  EXPECT_TRUE(l.robot.last_decoded()->has_torque);
  EXPECT_EQ(l.robot.last_decoded()->joint_torque, l.tau);
  l.robot.safety_stop(SafetyState::SafetyStopLevel1);
  EXPECT_EQ(l.robot.state(), SessionState::MonitoringWait);
  EXPECT_TRUE(l.robot.safe_hold());
  EXPECT_TRUE(l.robot.safety_stopped());
  EXPECT_EQ(l.robot.torque_command(), nullptr);
  EXPECT_EQ(l.robot.counters().safety_stops, 1u);
  EXPECT_EQ(l.robot.counters().safe_hold_entered, 1u);
  EXPECT_EQ(l.robot.counters().timeouts + l.robot.counters().quality_drops, 0u);
  l.cycle();
  EXPECT_EQ(l.client.latest().robot_info.safety_state, SafetyState::SafetyStopLevel1);
  // Out of COMMANDING_*: MONITORING_WAIT, or already MONITORING_READY again if the link is good (the
  // cycle closed after the stop re-evaluates the quality before the next message is built).
  EXPECT_TRUE(l.client.session_state() == SessionState::MonitoringWait ||
              l.client.session_state() == SessionState::MonitoringReady)
      << fri::to_string(l.client.session_state());
  EXPECT_FALSE(l.client.may_command());
  for (int i = 0; i < 300; ++i) {
    l.robot.request_commanding(true);
    l.cycle();
    ASSERT_NE(l.robot.state(), SessionState::CommandingWait) << i;
    ASSERT_NE(l.robot.state(), SessionState::CommandingActive) << i;
  }
  EXPECT_EQ(l.robot.state(), SessionState::MonitoringReady);  // the link is fine, the arm is stopped
  l.robot.safety_stop(SafetyState::SafetyStopLevel1);         // a second call is the same stop
  EXPECT_EQ(l.robot.counters().safety_stops, 1u);
  l.robot.clear_safety_stop();
  l.robot.request_commanding(true);
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  EXPECT_EQ(l.client.latest().robot_info.safety_state, SafetyState::NormalOperation);
  // Garbage from the client decodes to nothing: no last decoded command.
  const std::vector<std::uint8_t> garbage{0xff, 0x01, 0x02};
  l.robot.on_command(garbage, l.client_peer, l.now);
  EXPECT_EQ(l.robot.last_decoded(), nullptr);
}

namespace {

// Garbage and a torque command without a joint position (reflecting `seq`) from the client are
// malformed, counted once each, the second as a missing field.
void expect_undecodable_commands_malformed(Loop& l, std::uint32_t seq) {
  const std::vector<std::uint8_t> garbage{0x0a, 0x05, 0x01};
  EXPECT_EQ(l.robot.on_command(garbage, l.client_peer, l.now), CommandResult::Malformed);
  fri_test::CmdSpec torque_without_position;
  torque_without_position.n_position = -1;
  torque_without_position.refl = seq;
  EXPECT_EQ(l.robot.on_command(fri_test::command(torque_without_position).b, l.client_peer, l.now),
            CommandResult::Malformed);
  EXPECT_EQ(l.robot.counters().malformed, 2u);
  EXPECT_EQ(l.robot.counters().malformed_by_reason[static_cast<std::size_t>(DecodeStatus::MissingField)], 1u);
}

}  // namespace

TEST(FriRobotSession, CommandValidation) {
  Loop l;
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  Sender s{l};
  s.next_cycle();
  const std::uint32_t seq = l.robot.sequence();

  auto send = [&](CommandData c, const Peer& from) {
    std::size_t n = 0;
    EXPECT_EQ(encode_command(Version::V1_15, c, s.out, n), EncodeStatus::Ok);
    return l.robot.on_command(std::span(s.out.data(), n), from, l.now);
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
  CommandData wrench = c;
  wrench.has_wrench = true;  // a wrench in TORQUE mode
  EXPECT_EQ(send(wrench, l.client_peer), CommandResult::RejectedMode);
  EXPECT_EQ(l.robot.counters().rejected_mode, 1u);

  expect_undecodable_commands_malformed(l, seq);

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

// In the monitoring states the command data is not used: whatever KUKA's stock clients send is
// accepted -- 1.x echoes commandedJointPosition (however far from the measured position), 2.x
// sends the header only. Only from COMMANDING_WAIT on is the position checked.
TEST(FriRobotSession, MonitoringStatesAcceptWhatStockClientsSend) {
  for (Version v : kAllVersions) {
    SCOPED_TRACE(to_string(v));
    Loop l(fri_test::robot_config(v));
    l.robot.request_commanding(false);
    l.robot.start();
    l.robot.request_commanding(false);
    Sender s{l};
    JointArray far = l.meas.measured_joint_position;
    far[2] += 0.06;
    far[5] -= 1.0;
    int accepted = 0;
    for (int i = 0; i < 300; ++i) {
      s.next_cycle();
      ASSERT_NE(l.robot.state(), SessionState::CommandingWait);
      CommandData c = i % 2 ? position_command(far) : CommandData{};
      if (i % 3 == 0) {  // torques and wrenches are ignored as well
        c.has_torque = c.has_joint_position = c.has_wrench = true;
        c.joint_torque = l.tau;
      }
      accepted += s.send(c) == CommandResult::Accepted;
    }
    EXPECT_EQ(accepted, 300);
    EXPECT_EQ(l.robot.state(), SessionState::MonitoringReady);
    EXPECT_EQ(l.robot.counters().rejected_position + l.robot.counters().rejected_mode, 0u);
    // Commanding: now the far position is refused, the mirrored one taken.
    l.robot.request_commanding(true);
    s.next_cycle();
    s.next_cycle();
    ASSERT_EQ(l.robot.state(), SessionState::CommandingWait);
    CommandData mirror = position_command(l.meas.ipo_joint_position);
    mirror.has_torque = true;
    EXPECT_EQ(s.send(position_command(far)), CommandResult::RejectedPosition);
    EXPECT_EQ(s.send(mirror), CommandResult::Accepted);
  }
}

// TORQUE mode: KUKA's consistency checks want a torque in COMMANDING_WAIT too (its value is not
// used there). A client that mirrors positions only stays in COMMANDING_WAIT.
TEST(FriRobotSession, TorqueModeNeedsTorquesInCommandingWait) {
  Loop l;
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingWait), 0);
  Sender s{l};
  for (int i = 0; i < 50; ++i) {
    s.next_cycle();
    EXPECT_EQ(s.send(position_command(l.meas.ipo_joint_position)), CommandResult::Accepted);
  }
  EXPECT_EQ(l.robot.state(), SessionState::CommandingWait);
  EXPECT_GE(l.robot.counters().incomplete, 50u);
  CommandData with_torque = position_command(l.meas.ipo_joint_position);
  with_torque.has_torque = true;  // zero torque
  for (int i = 0; i < 11 && l.robot.state() == SessionState::CommandingWait; ++i) {
    s.next_cycle();
    EXPECT_EQ(s.send(with_torque), CommandResult::Accepted);
  }
  s.next_cycle();
  EXPECT_EQ(l.robot.state(), SessionState::CommandingActive);
}

// JOINT_POSITION mode: positions are the command, a torque is refused, never applied.
TEST(FriRobotSession, PositionModeRefusesTorques) {
  Loop l(fri_test::robot_config(Version::V2_5, ClientCommandMode::JointPosition));
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  Sender s{l};
  s.next_cycle();
  JointArray q = l.meas.ipo_joint_position;
  q[0] += 0.01;
  CommandData torque = position_command(q);
  torque.has_torque = true;
  torque.joint_torque = l.tau;
  EXPECT_EQ(s.send(torque), CommandResult::RejectedMode);
  EXPECT_EQ(l.robot.counters().rejected_mode, 1u);
  EXPECT_EQ(l.robot.torque_command(), nullptr);
  EXPECT_EQ(s.send(position_command(q)), CommandResult::Accepted);
  ASSERT_NE(l.robot.position_command(), nullptr);
  EXPECT_EQ(*l.robot.position_command(), q);
  EXPECT_EQ(l.robot.torque_command(), nullptr);
}

TEST(FriRobotSession, WrenchModeNeedsWrenchesAndNoCommandModeNeverCommands) {
  // The client's COMMANDING_WAIT reply carries a zero wrench, so WRENCH mode becomes active; our
  // client offers no wrench commanding (WrongCommandMode), its replies lack the wrench: timeout.
  Loop w(fri_test::robot_config(Version::V2_7, ClientCommandMode::Wrench));
  w.robot.start();
  ASSERT_GT(w.run_until(SessionState::CommandingActive), 0);
  EXPECT_EQ(w.client.command_mode(), ClientCommandMode::Wrench);
  w.cycle(Loop::Reply::None);
  std::size_t len = 0;
  EXPECT_EQ(w.client.build_command(w.meas.measured_joint_position, w.tau, w.buf, len), BuildStatus::WrongCommandMode);
  for (int i = 0; i < 6; ++i) w.cycle();
  EXPECT_LT(w.robot.state(), SessionState::CommandingWait);  // timed out (then READY again)
  EXPECT_EQ(w.robot.counters().timeouts, 1u);
  EXPECT_TRUE(w.robot.safe_hold());
  // A complete wrench command is taken, a torque is refused.
  w.robot.request_commanding(true);
  ASSERT_GT(w.run_until(SessionState::CommandingActive), 0);
  Sender s{w};
  s.next_cycle();
  CommandData c = position_command(w.meas.ipo_joint_position);
  c.has_wrench = true;
  c.wrench = {1, 2, 3, 0, 0, 0};
  EXPECT_EQ(s.send(c), CommandResult::Accepted);
  EXPECT_EQ(w.robot.last_command().wrench[2], 3.0);
  c.has_torque = true;
  EXPECT_EQ(s.send(c), CommandResult::RejectedMode);
  EXPECT_EQ(w.robot.torque_command(), nullptr);

  Loop n(fri_test::robot_config(Version::V1_15, ClientCommandMode::NoCommandMode));
  n.robot.start();
  EXPECT_EQ(n.run_until(SessionState::CommandingWait, 300), -1);
  EXPECT_EQ(n.robot.state(), SessionState::MonitoringReady);
}

// What goes out: robot info, IO values, the command mode; 1.x commandedJointPosition (the robot's
// setpoint, then the client's commanded position); 2.7 externalForce; nothing of another version.
TEST(FriRobotSession, SendsRobotInfoIoAndVersionFields) {
  for (Version v : kAllVersions) {
    SCOPED_TRACE(to_string(v));
    RobotSessionConfig rc = fri_test::robot_config(v);
    rc.robot_info = nominal_robot_info(ControlMode::JointImpedance);
    rc.io = fri_test::sample_io();
    Loop l(rc);
    l.meas.has_external_force = true;  // the simulator always offers it; only 2.7 sends it
    l.meas.external_force = {1, 2, 3, 4, 5, 6};
    l.robot.start();
    l.cycle();
    const MonitoringData& got = l.client.latest();
    fri_test::expect_equal(rc.robot_info, got.robot_info);
    fri_test::expect_equal(rc.io, got.io);
    EXPECT_EQ(got.client_command_mode, ClientCommandMode::Torque);
    EXPECT_EQ(got.has_commanded_joint_position, v == Version::V1_15);
    if (got.has_commanded_joint_position) {
      EXPECT_EQ(got.commanded_joint_position, l.meas.ipo_joint_position);
    }
    EXPECT_EQ(got.has_external_force, v == Version::V2_7);
    if (got.has_external_force) {
      EXPECT_EQ(got.external_force, l.meas.external_force);
    }

    RobotInfo stop = rc.robot_info;
    stop.safety_state = SafetyState::SafetyStopLevel1;
    stop.drive_state.fill(DriveState::Transitioning);
    l.robot.set_robot_info(stop);
    EXPECT_TRUE(l.robot.set_input(IoValue::boolean("MediaFlange.InputX3Pin1", IoDirection::Input, false)));
    EXPECT_FALSE(l.robot.set_input(IoValue::analog_value("Group.AnalogOut", IoDirection::Input, 1.0)));  // an output
    EXPECT_FALSE(l.robot.set_input(IoValue::digital_value("MediaFlange.InputX3Pin1", IoDirection::Input, 1)));  // type
    EXPECT_FALSE(l.robot.set_input(IoValue::boolean("unknown", IoDirection::Input, true)));
    l.cycle();
    fri_test::expect_equal(stop, l.client.latest().robot_info);
    EXPECT_EQ(l.client.latest().io.find("MediaFlange.InputX3Pin1")->digital, 0u);

    // While commanding, 1.x commandedJointPosition is what the client commanded.
    ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
    l.cycle();
    if (v == Version::V1_15) {
      EXPECT_EQ(l.client.latest().commanded_joint_position, l.meas.measured_joint_position);
    }
  }
}

TEST(FriRobotSession, IoWritesAreCheckedAndAppliedInCommandingActive) {
  RobotSessionConfig rc;
  rc.io = fri_test::sample_io();
  Loop l(rc);
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);
  ASSERT_EQ(l.client.set_output(IoValue::analog_value("Group.AnalogOut", IoDirection::Output, 7.5)), IoStatus::Ok);
  ASSERT_EQ(l.client.set_output(IoValue::digital_value("Group.Digital", IoDirection::Output, 12)), IoStatus::Ok);
  l.cycle();  // the answer carries both writes
  EXPECT_EQ(l.robot.counters().io_writes_applied, 2u);
  EXPECT_EQ(l.robot.io().find("Group.AnalogOut")->analog, 7.5);
  l.cycle();  // and the next message shows them
  EXPECT_EQ(l.client.latest().io.find("Group.AnalogOut")->analog, 7.5);
  EXPECT_EQ(l.client.latest().io.find("Group.Digital")->digital, 12u);

  Sender s{l};
  s.next_cycle();
  CommandData c = position_command(l.meas.ipo_joint_position);
  c.has_torque = true;
  for (const IoValue& bad : {IoValue::boolean("MediaFlange.InputX3Pin1", IoDirection::Output, false),  // an input
                             IoValue::boolean("Group.Digital", IoDirection::Output, true),            // wrong type
                             IoValue::analog_value("nowhere", IoDirection::Output, 1.0)}) {
    CommandData w = c;
    w.io.add(bad);
    EXPECT_EQ(s.send(w), CommandResult::RejectedIo) << bad.name_view();
  }
  EXPECT_EQ(l.robot.counters().rejected_io, 3u);
  EXPECT_EQ(l.robot.io().find("MediaFlange.InputX3Pin1")->digital, 1u);  // unchanged
}

TEST(FriRobotSession, NoHeapAllocation) {
  for (Version v : kAllVersions) {
    RobotSessionConfig rc = fri_test::robot_config(v);
    rc.io = fri_test::sample_io();
    Loop l(rc);
    l.robot.start();
    int active = 0;
    const auto n = testing_support::allocations_during([&] {
      for (int i = 0; i < 400; ++i) {
        l.cycle(i % 50 == 7 ? Loop::Reply::None : Loop::Reply::Auto);
        active += l.robot.state() == SessionState::CommandingActive;
      }
    });
    EXPECT_EQ(n, 0u) << to_string(v);
    EXPECT_GT(active, 100) << to_string(v);
  }
}
