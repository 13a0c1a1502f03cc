// Field-by-field comparison of decoded FRI messages for the tests (gtest EXPECTs, one per field,
// so a failure names the field).
#pragma once

#include <gtest/gtest.h>

#include "fri/messages.hpp"

namespace fri_test {

inline void expect_equal(const fri::RobotInfo& a, const fri::RobotInfo& b) {
  EXPECT_EQ(a.has_safety_state, b.has_safety_state);
  EXPECT_EQ(a.safety_state, b.safety_state);
  EXPECT_EQ(a.drive_state_count, b.drive_state_count);
  EXPECT_EQ(a.drive_state, b.drive_state);
  EXPECT_EQ(a.has_operation_mode, b.has_operation_mode);
  EXPECT_EQ(a.operation_mode, b.operation_mode);
  EXPECT_EQ(a.has_control_mode, b.has_control_mode);
  EXPECT_EQ(a.control_mode, b.control_mode);
}

inline void expect_equal(const fri::IoList& a, const fri::IoList& b) {
  ASSERT_EQ(a.count, b.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    EXPECT_EQ(a.values[i].name_view(), b.values[i].name_view()) << i;
    EXPECT_EQ(a.values[i].type, b.values[i].type) << i;
    EXPECT_EQ(a.values[i].direction, b.values[i].direction) << i;
    EXPECT_EQ(a.values[i].has_digital, b.values[i].has_digital) << i;
    EXPECT_EQ(a.values[i].digital, b.values[i].digital) << i;
    EXPECT_EQ(a.values[i].has_analog, b.values[i].has_analog) << i;
    if (a.values[i].has_analog) {
      EXPECT_EQ(a.values[i].analog, b.values[i].analog) << i;
    }
  }
}

inline void expect_equal(const fri::MonitoringData& a, const fri::MonitoringData& b) {
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.reflected_sequence, b.reflected_sequence);
  EXPECT_EQ(a.session_state, b.session_state);
  EXPECT_EQ(a.quality, b.quality);
  EXPECT_EQ(a.send_period_ms, b.send_period_ms);
  EXPECT_EQ(a.receive_multiplier, b.receive_multiplier);
  expect_equal(a.robot_info, b.robot_info);
  EXPECT_EQ(a.measured_joint_position, b.measured_joint_position);
  EXPECT_EQ(a.measured_torque, b.measured_torque);
  EXPECT_EQ(a.has_commanded_joint_position, b.has_commanded_joint_position);
  if (a.has_commanded_joint_position) {
    EXPECT_EQ(a.commanded_joint_position, b.commanded_joint_position);
  }
  EXPECT_EQ(a.has_commanded_torque, b.has_commanded_torque);
  if (a.has_commanded_torque) {
    EXPECT_EQ(a.commanded_torque, b.commanded_torque);
  }
  EXPECT_EQ(a.has_external_torque, b.has_external_torque);
  if (a.has_external_torque) {
    EXPECT_EQ(a.external_torque, b.external_torque);
  }
  EXPECT_EQ(a.has_external_force, b.has_external_force);
  if (a.has_external_force) {
    EXPECT_EQ(a.external_force, b.external_force);
  }
  expect_equal(a.io, b.io);
  EXPECT_EQ(a.has_timestamp, b.has_timestamp);
  EXPECT_EQ(a.timestamp_sec, b.timestamp_sec);
  EXPECT_EQ(a.timestamp_nanosec, b.timestamp_nanosec);
  EXPECT_EQ(a.has_ipo_joint_position, b.has_ipo_joint_position);
  if (a.has_ipo_joint_position) {
    EXPECT_EQ(a.ipo_joint_position, b.ipo_joint_position);
  }
  EXPECT_EQ(a.client_command_mode, b.client_command_mode);
  EXPECT_EQ(a.has_overlay_type, b.has_overlay_type);
  EXPECT_EQ(a.overlay_type, b.overlay_type);
  EXPECT_EQ(a.has_tracking_performance, b.has_tracking_performance);
  if (a.has_tracking_performance) {
    EXPECT_EQ(a.tracking_performance, b.tracking_performance);
  }
}

inline void expect_equal(const fri::CommandData& a, const fri::CommandData& b) {
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.reflected_sequence, b.reflected_sequence);
  EXPECT_EQ(a.has_joint_position, b.has_joint_position);
  if (a.has_joint_position) {
    EXPECT_EQ(a.joint_position, b.joint_position);
  }
  EXPECT_EQ(a.has_torque, b.has_torque);
  if (a.has_torque) {
    EXPECT_EQ(a.joint_torque, b.joint_torque);
  }
  EXPECT_EQ(a.has_wrench, b.has_wrench);
  if (a.has_wrench) {
    EXPECT_EQ(a.wrench, b.wrench);
  }
  expect_equal(a.io, b.io);
}

}  // namespace fri_test
