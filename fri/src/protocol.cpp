// Names of the protocol enums for logs (KUKA's names).
#include "fri/protocol.hpp"

namespace fri {

const char* to_string(SessionState s) noexcept {
  switch (s) {
    case SessionState::Idle: return "IDLE";
    case SessionState::MonitoringWait: return "MONITORING_WAIT";
    case SessionState::MonitoringReady: return "MONITORING_READY";
    case SessionState::CommandingWait: return "COMMANDING_WAIT";
    case SessionState::CommandingActive: return "COMMANDING_ACTIVE";
  }
  return "?";
}

const char* to_string(Quality q) noexcept {
  switch (q) {
    case Quality::Poor: return "POOR";
    case Quality::Fair: return "FAIR";
    case Quality::Good: return "GOOD";
    case Quality::Excellent: return "EXCELLENT";
  }
  return "?";
}

const char* to_string(ClientCommandMode m) noexcept {
  switch (m) {
    case ClientCommandMode::NoCommandMode: return "NO_COMMAND_MODE";
    case ClientCommandMode::JointPosition: return "JOINT_POSITION";  // 1.x: POSITION
    case ClientCommandMode::Wrench: return "WRENCH";
    case ClientCommandMode::Torque: return "TORQUE";
    case ClientCommandMode::CartesianPose: return "CARTESIAN_POSE";
  }
  return "?";
}

const char* to_string(SafetyState s) noexcept {
  switch (s) {
    case SafetyState::NormalOperation: return "NORMAL_OPERATION";
    case SafetyState::SafetyStopLevel0: return "SAFETY_STOP_LEVEL_0";
    case SafetyState::SafetyStopLevel1: return "SAFETY_STOP_LEVEL_1";
    case SafetyState::SafetyStopLevel2: return "SAFETY_STOP_LEVEL_2";
  }
  return "?";
}

const char* to_string(DriveState s) noexcept {
  switch (s) {
    case DriveState::Off: return "OFF";
    case DriveState::Transitioning: return "TRANSITIONING";
    case DriveState::Active: return "ACTIVE";
  }
  return "?";
}

const char* to_string(OperationMode m) noexcept {
  switch (m) {
    case OperationMode::TestMode1: return "TEST_MODE_1";
    case OperationMode::TestMode2: return "TEST_MODE_2";
    case OperationMode::AutomaticMode: return "AUTOMATIC_MODE";
  }
  return "?";
}

const char* to_string(ControlMode m) noexcept {
  switch (m) {
    case ControlMode::Position: return "POSITION_CONTROLMODE";
    case ControlMode::CartesianImpedance: return "CARTESIAN_IMPEDANCE_CONTROLMODE";
    case ControlMode::JointImpedance: return "JOINT_IMPEDANCE_CONTROLMODE";
    case ControlMode::NoControl: return "NO_CONTROLMODE";
  }
  return "?";
}

const char* to_string(OverlayType t) noexcept {
  switch (t) {
    case OverlayType::NoOverlay: return "NO_OVERLAY";
    case OverlayType::Joint: return "JOINT";
    case OverlayType::Cartesian: return "CARTESIAN";
  }
  return "?";
}

const char* to_string(IoType t) noexcept {
  switch (t) {
    case IoType::Boolean: return "BOOLEAN";
    case IoType::Digital: return "DIGITAL";
    case IoType::Analog: return "ANALOG";
  }
  return "?";
}

const char* to_string(IoDirection d) noexcept {
  switch (d) {
    case IoDirection::Input: return "INPUT";
    case IoDirection::Output: return "OUTPUT";
  }
  return "?";
}

}  // namespace fri
