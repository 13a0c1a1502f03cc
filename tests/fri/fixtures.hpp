// Shared test data for the FRI tests: a fully populated monitoring message and command.
#pragma once

#include "fri/messages.hpp"

namespace fri_test {

inline fri::MonitoringData sample_monitoring(std::uint32_t seq = 41) {
  fri::MonitoringData m;
  m.sequence = seq;
  m.reflected_sequence = 17;
  m.session_state = fri::SessionState::CommandingActive;
  m.quality = fri::Quality::Good;
  m.send_period_ms = 1;
  m.receive_multiplier = 1;
  for (std::size_t i = 0; i < fri::kNumJoints; ++i) {
    m.measured_joint_position[i] = 0.1 * static_cast<double>(i) - 0.3;
    m.measured_torque[i] = 1.5 * static_cast<double>(i);
    m.commanded_torque[i] = -0.25 * static_cast<double>(i);
    m.external_torque[i] = 0.01 * static_cast<double>(i);
    m.ipo_joint_position[i] = 0.1 * static_cast<double>(i) - 0.29;
  }
  m.has_commanded_torque = m.has_external_torque = m.has_ipo_joint_position = true;
  m.client_command_mode = fri::ClientCommandMode::Torque;
  m.has_timestamp = true;
  m.timestamp_sec = 1700000000;
  m.timestamp_nanosec = 123456789;
  return m;
}

inline fri::CommandData sample_command(std::uint32_t seq = 9) {
  fri::CommandData c;
  c.sequence = seq;
  c.reflected_sequence = 41;
  c.has_joint_position = c.has_torque = true;
  for (std::size_t i = 0; i < fri::kNumJoints; ++i) {
    c.joint_position[i] = 0.2 * static_cast<double>(i);
    c.joint_torque[i] = 3.0 - static_cast<double>(i);
  }
  return c;
}

}  // namespace fri_test
