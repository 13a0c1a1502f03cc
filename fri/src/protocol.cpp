// Names of the protocol enums for logs.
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
    case ClientCommandMode::JointPosition: return "JOINT_POSITION";
    case ClientCommandMode::Wrench: return "WRENCH";
    case ClientCommandMode::Torque: return "TORQUE";
    case ClientCommandMode::CartesianPose: return "CARTESIAN_POSE";
  }
  return "?";
}

}  // namespace fri
