// ClientSession against RobotSession for each version and both command modes we command (TORQUE,
// JOINT_POSITION), over many cycles: every answer accepted, every applied command the one sent,
// nothing malformed or rejected on either side, counters consistent; the 2.7 client detecting
// the framing by itself; IO outputs round-tripping through the robot.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "loop.hpp"

using namespace fri;
using fri_test::Loop;

namespace {
struct Case {
  Version version;
  ClientCommandMode mode;
  bool detect;  // the client detects the framing (configured 1.15)
};
std::vector<Case> cases() {
  std::vector<Case> c;
  for (Version v : kAllVersions)
    for (ClientCommandMode m : {ClientCommandMode::Torque, ClientCommandMode::JointPosition}) c.push_back({v, m, false});
  c.push_back({Version::V2_7, ClientCommandMode::Torque, true});
  c.push_back({Version::V2_5, ClientCommandMode::JointPosition, true});
  return c;
}
struct Exchange : ::testing::TestWithParam<Case> {};
}  // namespace

INSTANTIATE_TEST_SUITE_P(VersionsAndModes, Exchange, ::testing::ValuesIn(cases()), [](const auto& info) {
  return fri_test::version_name(info.param.version) +
         (info.param.mode == ClientCommandMode::Torque ? "_torque" : "_position") + (info.param.detect ? "_detect" : "");
});

TEST_P(Exchange, ClientAndRobotSessionsCommandEachOther) {
  const Case c = GetParam();
  RobotSessionConfig rc = fri_test::robot_config(c.version, c.mode);
  rc.io = fri_test::sample_io();
  // Detecting: configured with the other framing than the robot's (1.15 for a 2.7 robot, 2.7 for 2.5).
  ClientConfig cc = fri_test::client_config(!c.detect ? c.version : is_framed(c.version) ? Version::V1_15 : Version::V2_7);
  cc.detect_framing = c.detect;
  Loop l(rc, cc);
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive, 500), 0);
  EXPECT_EQ(l.client.version(), c.version);
  if (c.detect) {
    EXPECT_TRUE(l.client.detection().done);
    EXPECT_EQ(l.client.detection().found, is_framed(c.version) ? Framing::LengthCrc : Framing::Bare);
  }
  constexpr int kCycles = 1000;
  for (int k = 0; k < kCycles; ++k) {
    for (std::size_t j = 0; j < kNumJoints; ++j) l.tau[j] = 0.01 * k - 0.1 * static_cast<double>(j);
    l.meas.ipo_joint_position[0] = l.meas.measured_joint_position[0] + 0.001 * std::sin(0.01 * k);
    if (k % 100 == 50) {
      ASSERT_EQ(l.client.set_output(IoValue::digital_value("Group.Digital", IoDirection::Output, k)), IoStatus::Ok);
    }
    ASSERT_EQ(l.cycle(), CommandResult::Accepted) << k;
    ASSERT_EQ(l.robot.state(), SessionState::CommandingActive) << k;
    if (c.mode == ClientCommandMode::Torque) {
      ASSERT_NE(l.robot.torque_command(), nullptr);
      EXPECT_EQ(*l.robot.torque_command(), l.tau);
    } else {
      ASSERT_NE(l.robot.position_command(), nullptr);
      EXPECT_EQ(*l.robot.position_command(), l.client.latest().ipo_joint_position);
    }
  }
  EXPECT_EQ(l.robot.io().find("Group.Digital")->digital, 950u);
  EXPECT_EQ(l.client.latest().has_external_force, c.version == Version::V2_7);
  EXPECT_EQ(l.client.latest().has_commanded_joint_position, c.version == Version::V1_15);
  const RobotCounters& r = l.robot.counters();
  EXPECT_EQ(r.malformed + r.foreign + r.duplicate + r.rejected_sequence + r.rejected_position + r.rejected_mode +
                r.rejected_io + r.timeouts + r.quality_drops + r.safe_hold_entered,
            0u);
  EXPECT_EQ(r.commands_received, r.cycles);  // every message answered and taken
  EXPECT_EQ(r.io_writes_applied, 10u);
  const ClientCounters& k = l.client.counters();
  EXPECT_EQ(k.malformed + k.lost + k.duplicate + k.out_of_order + k.foreign + k.late, 0u);
  EXPECT_EQ(k.accepted, r.cycles);
  EXPECT_EQ(k.replies_built + k.commands_built + k.position_commands_built, r.cycles);
  EXPECT_EQ(c.mode == ClientCommandMode::Torque ? k.commands_built : k.position_commands_built,
            static_cast<std::uint64_t>(kCycles + 1));
}
