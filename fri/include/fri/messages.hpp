// The decoded content of the two FRI datagrams as plain fixed-size structs (no nanopb, no heap).
// Only the fields the controller and the robot simulator use are carried; the codec ignores the
// others on decode and leaves them out on encode.
#pragma once

#include <array>
#include <cstdint>

#include "fri/protocol.hpp"

namespace fri {

using JointArray = std::array<double, kNumJoints>;

// Robot -> client, every send period.
struct MonitoringData {
  std::uint32_t sequence = 0;            // robot's own sequence counter
  std::uint32_t reflected_sequence = 0;  // last command sequence the robot received
  SessionState session_state = SessionState::Idle;
  Quality quality = Quality::Poor;
  std::uint32_t send_period_ms = 1;
  std::uint32_t receive_multiplier = 1;
  JointArray measured_joint_position{};  // rad        (required)
  JointArray measured_torque{};          // N m        (required)
  bool has_commanded_torque = false;
  JointArray commanded_torque{};         // N m
  bool has_external_torque = false;
  JointArray external_torque{};          // N m
  bool has_ipo_joint_position = false;
  JointArray ipo_joint_position{};       // rad, the robot's interpolator position
  ClientCommandMode client_command_mode = ClientCommandMode::NoCommandMode;
  bool has_timestamp = false;
  std::uint32_t timestamp_sec = 0;
  std::uint32_t timestamp_nanosec = 0;
};

// Client -> robot, the answer to one monitoring message.
struct CommandData {
  std::uint32_t sequence = 0;            // client's own sequence counter
  std::uint32_t reflected_sequence = 0;  // sequence of the monitoring message answered
  bool has_joint_position = false;
  JointArray joint_position{};           // rad; required whenever has_torque
  bool has_torque = false;
  JointArray joint_torque{};             // N m
};

}  // namespace fri
