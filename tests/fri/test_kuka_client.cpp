// KUKA's stock FRI clients against our RobotSession, for each version. The stock client is
// emulated from the behaviour of KUKA's FRI Client SDK (ClientApplication::step, LBRClient and
// the torque / joint overlay examples) and written with the independent wire writer (wire.hpp),
// not our encoder:
//   * no answer in IDLE; one answer per receiveMultiplier messages; own sequence counter from 0;
//   * MONITORING_*: 1.x LBRClient::monitor() commands getCommandedJointPosition(), 2.x sends the
//     header only;
//   * COMMANDING_WAIT: the ipo joint position ("mirrored"); a torque client adds its torques,
//     reset to zero in MONITORING_READY ("we have to command them all the time; even in
//     waitForCommand() ... due to consistency checks");
//   * COMMANDING_ACTIVE: the ipo position, plus a torque sine (torque client) or plus a joint sine
//     offset (joint overlay client).
// The robot here is not where it is commanded to be: joint 3 sags 0.06 rad below its setpoint
// (gravity, a push). KUKA's 1.15 stock client then echoes a position 0.06 rad from the measured
// one; every command must still be accepted (a client that is not at that boundary gets none accepted).
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "fixtures.hpp"
#include "fri/robot_session.hpp"
#include "wire.hpp"

using namespace fri;

namespace {

struct StockClient {
  Version version;
  bool torque_client;      // LBRTorqueSineOverlay, else LBRJointSineOverlay
  std::uint32_t sequence = 0;
  std::uint32_t since_send = 0;
  double phi = 0.0;
  JointArray torques{};
  JointArray last_torque{}, last_position{};

  std::optional<std::vector<std::uint8_t>> answer(const MonitoringData& m) {
    using namespace fri_test::tag;
    if (m.session_state == SessionState::Idle) return std::nullopt;
    if (m.session_state == SessionState::MonitoringReady) torques = JointArray{}, phi = 0.0;
    fri_test::Wire cd;
    auto put = [&](int field, const JointArray& a) {
      fri_test::Wire jv;
      for (double x : a) jv.dbl(kJvValue, x);
      cd.sub(field, jv);
    };
    const bool torque_mode = m.client_command_mode == ClientCommandMode::Torque;
    switch (m.session_state) {
      case SessionState::MonitoringWait:
      case SessionState::MonitoringReady:
        if (version == Version::V1_15) put(kCdJointPosition, last_position = m.commanded_joint_position);
        break;
      case SessionState::CommandingWait:
        put(kCdJointPosition, last_position = m.ipo_joint_position);
        if (torque_client && torque_mode) put(kCdJointTorque, last_torque = torques);
        break;
      case SessionState::CommandingActive: {
        last_position = m.ipo_joint_position;
        phi += 2 * M_PI * 0.25 * 0.001;
        if (!torque_client) last_position[0] += 0.02 * std::sin(phi);
        put(kCdJointPosition, last_position);
        if (torque_client && torque_mode) {
          torques.fill(0.0);
          torques[1] = 1.5 * std::sin(phi);
          put(kCdJointTorque, last_torque = torques);
        }
        break;
      }
      case SessionState::Idle: break;
    }
    if (++since_send < m.receive_multiplier) return std::nullopt;
    since_send = 0;
    fri_test::Wire msg;
    msg.sub(kCmdHeader, fri_test::header(fri_test::kCommandMessageId, sequence++, m.sequence));
    if (!cd.b.empty()) msg.sub(kCmdCommandData, cd);
    return fri_test::datagram(version, msg);
  }
};

struct Case {
  Version version;
  bool torque_client;
};

struct KukaClient : ::testing::TestWithParam<Case> {};

std::vector<Case> cases() {
  std::vector<Case> c;
  for (Version v : kAllVersions) c.push_back({v, true}), c.push_back({v, false});
  return c;
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Versions, KukaClient, ::testing::ValuesIn(cases()), [](const auto& info) {
  return fri_test::version_name(info.param.version) + (info.param.torque_client ? "_torque" : "_joint_overlay");
});

TEST_P(KukaClient, EveryCommandOfTheStockClientIsAccepted) {
  const Case c = GetParam();
  Peer client;
  ASSERT_TRUE(Peer::parse("192.170.10.100", 30200, client));
  RobotSessionConfig rc;
  rc.version = c.version;
  rc.command_mode = c.torque_client ? ClientCommandMode::Torque : ClientCommandMode::JointPosition;
  RobotSession robot(client, rc);
  robot.start();

  MonitoringData meas = fri_test::sample_monitoring(1, c.version);
  meas.ipo_joint_position = meas.measured_joint_position;  // the setpoint
  meas.measured_joint_position[2] -= 0.06;                 // the robot sags 0.06 rad below it
  StockClient stock{c.version, c.torque_client};
  std::vector<std::uint8_t> out(kMaxDatagramSize);
  constexpr int kCycles = 5000;
  int answers = 0, accepted = 0, active = 0, echo_far = 0;
  std::int64_t now = 0;
  for (int k = 0; k < kCycles; ++k) {
    now += 1'000'000;
    std::size_t len = 0;
    ASSERT_EQ(robot.build_monitoring(meas, now, out, len), EncodeStatus::Ok);
    MonitoringData seen;  // what the stock client reads (our decoder; checked on its own elsewhere)
    ASSERT_EQ(decode_monitoring(c.version, std::span(out.data(), len), seen), DecodeStatus::Ok);
    const auto reply = stock.answer(seen);
    if (!reply) continue;
    ++answers;
    if (seen.session_state <= SessionState::MonitoringReady && c.version == Version::V1_15 &&
        std::fabs(stock.last_position[2] - meas.measured_joint_position[2]) > 0.05)
      ++echo_far;
    const CommandResult r = robot.on_command(*reply, client, now + 200'000);
    accepted += r == CommandResult::Accepted;
    ASSERT_EQ(r, CommandResult::Accepted) << "cycle " << k << " in " << to_string(seen.session_state);
    if (robot.state() == SessionState::CommandingActive) {
      ++active;
      if (c.torque_client) {
        ASSERT_NE(robot.torque_command(), nullptr);
        EXPECT_EQ(*robot.torque_command(), stock.last_torque);
      } else {
        ASSERT_NE(robot.position_command(), nullptr);
        EXPECT_EQ(*robot.position_command(), stock.last_position);
      }
    }
  }
  EXPECT_EQ(accepted, answers);
  EXPECT_GE(answers, kCycles - 1);  // the first message says MONITORING_WAIT already (start() before it)
  EXPECT_GT(active, kCycles - 200);  // the session reached COMMANDING_ACTIVE and stayed there
  if (c.version == Version::V1_15) {
    EXPECT_GT(echo_far, 50);  // the echoes really were 0.06 rad away
  }
  const RobotCounters& k = robot.counters();
  EXPECT_EQ(k.malformed + k.rejected_position + k.rejected_mode + k.rejected_sequence + k.duplicate + k.timeouts, 0u);
  EXPECT_EQ(robot.state(), SessionState::CommandingActive);
}
