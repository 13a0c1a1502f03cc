// Names of the protocol enums for logs (KUKA's names).
#include "fri/protocol.hpp"

#include <iterator>

#include "enum_names.hpp"

namespace fri {

namespace {
// In enumerator order.
constexpr const char* kSessionStateNames[] = {"IDLE", "MONITORING_WAIT", "MONITORING_READY", "COMMANDING_WAIT",
                                              "COMMANDING_ACTIVE"};
constexpr const char* kQualityNames[] = {"POOR", "FAIR", "GOOD", "EXCELLENT"};
constexpr const char* kClientCommandModeNames[] = {"NO_COMMAND_MODE", "JOINT_POSITION" /* 1.x: POSITION */, "WRENCH",
                                                   "TORQUE", "CARTESIAN_POSE"};
constexpr const char* kSafetyStateNames[] = {"NORMAL_OPERATION", "SAFETY_STOP_LEVEL_0", "SAFETY_STOP_LEVEL_1",
                                             "SAFETY_STOP_LEVEL_2"};
constexpr const char* kDriveStateNames[] = {"OFF", "TRANSITIONING", "ACTIVE"};
constexpr const char* kOperationModeNames[] = {"TEST_MODE_1", "TEST_MODE_2", "AUTOMATIC_MODE"};
constexpr const char* kControlModeNames[] = {"POSITION_CONTROLMODE", "CARTESIAN_IMPEDANCE_CONTROLMODE",
                                             "JOINT_IMPEDANCE_CONTROLMODE", "NO_CONTROLMODE"};
constexpr const char* kOverlayTypeNames[] = {"NO_OVERLAY", "JOINT", "CARTESIAN"};
constexpr const char* kIoTypeNames[] = {"BOOLEAN", "DIGITAL", "ANALOG"};
constexpr const char* kIoDirectionNames[] = {"INPUT", "OUTPUT"};

static_assert(std::size(kSessionStateNames) == kMaxSessionState + 1);
static_assert(std::size(kQualityNames) == kMaxQuality + 1);
static_assert(std::size(kClientCommandModeNames) == kMaxClientCommandMode + 1);
static_assert(std::size(kSafetyStateNames) == kMaxSafetyState + 1);
static_assert(std::size(kDriveStateNames) == kMaxDriveState + 1);
static_assert(std::size(kOperationModeNames) == kMaxOperationMode + 1);
static_assert(std::size(kControlModeNames) == kMaxControlMode + 1);
static_assert(std::size(kOverlayTypeNames) == kMaxOverlayType + 1);
static_assert(std::size(kIoTypeNames) == kMaxIoType + 1);
static_assert(std::size(kIoDirectionNames) == kMaxIoDirection + 1);
}  // namespace

const char* to_string(SessionState s) noexcept { return detail::enum_name(s, kSessionStateNames); }
const char* to_string(Quality q) noexcept { return detail::enum_name(q, kQualityNames); }
const char* to_string(ClientCommandMode m) noexcept { return detail::enum_name(m, kClientCommandModeNames); }
const char* to_string(SafetyState s) noexcept { return detail::enum_name(s, kSafetyStateNames); }
const char* to_string(DriveState s) noexcept { return detail::enum_name(s, kDriveStateNames); }
const char* to_string(OperationMode m) noexcept { return detail::enum_name(m, kOperationModeNames); }
const char* to_string(ControlMode m) noexcept { return detail::enum_name(m, kControlModeNames); }
const char* to_string(OverlayType t) noexcept { return detail::enum_name(t, kOverlayTypeNames); }
const char* to_string(IoType t) noexcept { return detail::enum_name(t, kIoTypeNames); }
const char* to_string(IoDirection d) noexcept { return detail::enum_name(d, kIoDirectionNames); }

}  // namespace fri
