// The decoded content of the two FRI datagrams as plain fixed-size structs (no nanopb, no heap),
// the same for every version (fri/version.hpp says which fields a version's layout has).
//
// Carried: everything the controller and the robot simulator use, plus robot info, IO values,
// overlay data, 1.x commandedJointPosition and 2.7 externalForce. Not carried (decoded and
// checked by the codec, then dropped): transformations, Cartesian poses, redundancy information,
// the end-of-message block. A has_* flag says whether an optional field is present; encode writes
// exactly the present fields; a field the version's layout does not have is an encode error.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "fri/protocol.hpp"

namespace fri {

using JointArray = std::array<double, kNumJoints>;
using Wrench = std::array<double, kCartesianVectorSize>;  // Fx Fy Fz (N), Tx Ty Tz (N m)

// One FriIOValue. BOOLEAN and DIGITAL carry digitalValue (a boolean is 0 or 1), ANALOG carries
// analogValue; exactly that one value field is present (io_value_consistent).
struct IoValue {
  std::array<char, kMaxNameLength + 1> name{};  // NUL-terminated, at most 63 bytes
  IoType type = IoType::Boolean;
  IoDirection direction = IoDirection::Input;
  bool has_digital = false;
  std::uint64_t digital = 0;
  bool has_analog = false;
  double analog = 0.0;

  std::string_view name_view() const noexcept;
  bool set_name(std::string_view n) noexcept;  // false (unchanged) if longer than 63 bytes
  // A consistent value of each type.
  static IoValue boolean(std::string_view name, IoDirection dir, bool value) noexcept;
  static IoValue digital_value(std::string_view name, IoDirection dir, std::uint64_t value) noexcept;
  static IoValue analog_value(std::string_view name, IoDirection dir, double value) noexcept;
};
bool io_value_consistent(const IoValue& v) noexcept;  // the value rule above and enums in range
bool operator==(const IoValue& a, const IoValue& b) noexcept;

// readIORequest / writeIORequest: up to 10 values.
struct IoList {
  std::uint8_t count = 0;
  std::array<IoValue, kMaxIoValues> values{};

  bool add(const IoValue& v) noexcept;                       // false when full
  const IoValue* find(std::string_view name) const noexcept;  // nullptr if absent
  IoValue* find(std::string_view name) noexcept;
};
bool operator==(const IoList& a, const IoList& b) noexcept;  // the first `count` values

// RobotInfo (numberOfJoints is always 7 and not carried).
struct RobotInfo {
  bool has_safety_state = false;
  SafetyState safety_state = SafetyState::NormalOperation;
  std::uint8_t drive_state_count = 0;  // 0 (absent) or 7: one per joint
  std::array<DriveState, kNumJoints> drive_state{};
  bool has_operation_mode = false;
  OperationMode operation_mode = OperationMode::TestMode1;
  bool has_control_mode = false;
  ControlMode control_mode = ControlMode::Position;
};

// Robot -> client, every send period.
struct MonitoringData {
  std::uint32_t sequence = 0;            // robot's own sequence counter
  std::uint32_t reflected_sequence = 0;  // last command sequence the robot received
  SessionState session_state = SessionState::Idle;
  Quality quality = Quality::Poor;
  std::uint32_t send_period_ms = 1;
  std::uint32_t receive_multiplier = 1;
  RobotInfo robot_info{};
  JointArray measured_joint_position{};  // rad        (required)
  JointArray measured_torque{};          // N m        (required)
  bool has_commanded_joint_position = false;  // 1.x only
  JointArray commanded_joint_position{};      // rad, the robot's commanded (setpoint) position
  bool has_commanded_torque = false;
  JointArray commanded_torque{};         // N m
  bool has_external_torque = false;
  JointArray external_torque{};          // N m
  bool has_external_force = false;       // 2.7 only
  Wrench external_force{};               // estimated external wrench at the flange
  IoList io{};                           // readIORequest: the configured IO values
  bool has_timestamp = false;
  std::uint32_t timestamp_sec = 0;
  std::uint32_t timestamp_nanosec = 0;
  bool has_ipo_joint_position = false;
  JointArray ipo_joint_position{};       // rad, the robot's interpolator position
  ClientCommandMode client_command_mode = ClientCommandMode::NoCommandMode;  // absent -> NoCommandMode
  bool has_overlay_type = false;
  OverlayType overlay_type = OverlayType::NoOverlay;
  bool has_tracking_performance = false;
  double tracking_performance = 0.0;     // 0..1
};

// Client -> robot, the answer to one monitoring message.
struct CommandData {
  std::uint32_t sequence = 0;            // client's own sequence counter
  std::uint32_t reflected_sequence = 0;  // sequence of the monitoring message answered
  bool has_joint_position = false;
  JointArray joint_position{};           // rad; required whenever has_torque
  bool has_torque = false;
  JointArray joint_torque{};             // N m
  bool has_wrench = false;
  Wrench wrench{};                       // cartesianWrenchFeedForward
  IoList io{};                           // writeIORequest: outputs to set
};

}  // namespace fri
