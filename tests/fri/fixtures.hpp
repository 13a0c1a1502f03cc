// Shared test data for the FRI tests: monitoring messages and commands with every field set that
// the version's layout has, IO values of each type, and a name for parameterised version tests.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fri/codec.hpp"

namespace fri_test {

// Three IO values, one of each type, as a robot's FRI configuration would list them.
inline fri::IoList sample_io() {
  fri::IoList l;
  l.add(fri::IoValue::boolean("MediaFlange.InputX3Pin1", fri::IoDirection::Input, true));
  l.add(fri::IoValue::digital_value("Group.Digital", fri::IoDirection::Output, 0xDEADBEEFCAFEull));
  l.add(fri::IoValue::analog_value("Group.AnalogOut", fri::IoDirection::Output, -3.25));
  return l;
}

inline fri::MonitoringData sample_monitoring(std::uint32_t seq = 41, fri::Version v = fri::Version::V1_15) {
  fri::MonitoringData m;
  m.sequence = seq;
  m.reflected_sequence = 17;
  m.session_state = fri::SessionState::CommandingActive;
  m.quality = fri::Quality::Good;
  m.send_period_ms = 2;
  m.receive_multiplier = 1;
  m.robot_info.has_safety_state = true;
  m.robot_info.safety_state = fri::SafetyState::SafetyStopLevel1;
  m.robot_info.drive_state_count = fri::kNumJoints;
  for (std::size_t i = 0; i < fri::kNumJoints; ++i)
    m.robot_info.drive_state[i] = static_cast<fri::DriveState>(i % 3);
  m.robot_info.has_operation_mode = true;
  m.robot_info.operation_mode = fri::OperationMode::TestMode2;
  m.robot_info.has_control_mode = true;
  m.robot_info.control_mode = fri::ControlMode::JointImpedance;
  // Literal positions: a computed a * i + b may be contracted to an FMA in one inlined copy and not in
  // another (the sanitizer builds do), and the tests compare what was sent with a second copy bitwise.
  constexpr fri::JointArray kMeasured = {-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3};
  constexpr fri::JointArray kCommanded = {-0.31, -0.21, -0.11, -0.01, 0.09, 0.19, 0.29};
  constexpr fri::JointArray kIpo = {-0.29, -0.19, -0.09, 0.01, 0.11, 0.21, 0.31};
  m.measured_joint_position = kMeasured;
  m.commanded_joint_position = kCommanded;
  m.ipo_joint_position = kIpo;
  for (std::size_t i = 0; i < fri::kNumJoints; ++i) {
    m.measured_torque[i] = 1.5 * static_cast<double>(i);
    m.commanded_torque[i] = -0.25 * static_cast<double>(i);
    m.external_torque[i] = 0.01 * static_cast<double>(i);
  }
  m.has_commanded_joint_position = fri::has_commanded_joint_position(v);
  m.has_commanded_torque = m.has_external_torque = m.has_ipo_joint_position = true;
  m.has_external_force = fri::has_external_force(v);
  m.external_force = {1.5, -2.5, 30.0, 0.125, -0.25, 0.5};
  m.io = sample_io();
  m.client_command_mode = fri::ClientCommandMode::Torque;
  m.has_overlay_type = true;
  m.overlay_type = fri::OverlayType::Joint;
  m.has_tracking_performance = true;
  m.tracking_performance = 0.875;
  m.has_timestamp = true;
  m.timestamp_sec = 1700000000;
  m.timestamp_nanosec = 123456789;
  return m;
}

inline fri::CommandData sample_command(std::uint32_t seq = 9) {
  fri::CommandData c;
  c.sequence = seq;
  c.reflected_sequence = 41;
  c.has_joint_position = c.has_torque = c.has_wrench = true;
  for (std::size_t i = 0; i < fri::kNumJoints; ++i) {
    c.joint_position[i] = 0.2 * static_cast<double>(i);
    c.joint_torque[i] = 3.0 - static_cast<double>(i);
  }
  c.wrench = {10.0, -20.0, 5.5, 0.5, -1.5, 2.25};
  c.io.add(fri::IoValue::boolean("Out.Bool", fri::IoDirection::Output, false));
  c.io.add(fri::IoValue::digital_value("Group.Digital", fri::IoDirection::Output, 42));
  c.io.add(fri::IoValue::analog_value("Group.AnalogOut", fri::IoDirection::Output, 1.0 / 3.0));
  return c;
}

// The datagram of a message in version v (the encode must succeed).
inline std::vector<std::uint8_t> encoded(fri::Version v, const fri::MonitoringData& m) {
  std::vector<std::uint8_t> b(fri::kMaxDatagramSize);
  std::size_t len = 0;
  EXPECT_EQ(fri::encode_monitoring(v, m, b, len), fri::EncodeStatus::Ok);
  b.resize(len);
  return b;
}
inline std::vector<std::uint8_t> encoded(fri::Version v, const fri::CommandData& c) {
  std::vector<std::uint8_t> b(fri::kMaxDatagramSize);
  std::size_t len = 0;
  EXPECT_EQ(fri::encode_command(v, c, b, len), fri::EncodeStatus::Ok);
  b.resize(len);
  return b;
}

// gtest parameter name: "v1_15", "v2_5", "v2_7".
inline std::string version_name(fri::Version v) {
  std::string s = std::string("v") + fri::to_string(v);
  for (char& c : s)
    if (c == '.') c = '_';
  return s;
}

}  // namespace fri_test
