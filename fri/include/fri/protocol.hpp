// The FRI protocol constants in one place: message identifiers, enum values, sizes and tag
// numbers of fri/proto/fri_<version>.proto, mirrored for C++ code that must not see nanopb.
//
// Rules: these values are the wire contract (KUKA's, versions 1.15, 2.5 and 2.7). Each
// per-version codec (fri/src/codec_<version>.cpp) static_asserts them against its generated
// nanopb header, so a change of a .proto or .options file that is not mirrored here fails the build.
#pragma once

#include <cstddef>
#include <cstdint>

namespace fri {

inline constexpr std::size_t kNumJoints = 7;  // LBR iiwa: 7 values in every JointValues

// Message identifiers (MessageHeader.messageIdentifier), the same in every version.
inline constexpr std::uint32_t kLbrMonitoringMessageId = 0x245142;  // robot -> client
inline constexpr std::uint32_t kLbrCommandMessageId = 0x34001;      // client -> robot

// Datagram sizes: KUKA's receive and send buffers are 1500 bytes in both directions
// (FRI_MONITOR_MSG_MAX_SIZE, FRI_COMMAND_MSG_MAX_SIZE of the Client SDK), in 2.7 including the 8
// framing bytes. A longer datagram is rejected as Oversized; an encode that would exceed it is
// TooLarge. (Every field at its maximum would not fit: nanopb's worst case is ~2.4 KB.)
inline constexpr std::size_t kMaxDatagramSize = 1500;
inline constexpr std::size_t kMaxMonitoringMessageSize = kMaxDatagramSize;
inline constexpr std::size_t kMaxCommandMessageSize = kMaxDatagramSize;

// Bounds of KUKA's generated code (fri_<version>.options).
inline constexpr std::size_t kMaxNameLength = 63;       // IO and transformation names (char[64])
inline constexpr std::size_t kMaxIoValues = 10;          // readIORequest / writeIORequest
inline constexpr std::size_t kMaxTransformations = 5;    // requested / commanded transformations
inline constexpr std::size_t kCartesianVectorSize = 6;   // wrench: Fx Fy Fz Tx Ty Tz
inline constexpr std::size_t kQuaternionPoseSize = 7;    // 2.x transformation: x y z qw qx qy qz
inline constexpr std::size_t kTransformationMatrixSize = 12;  // 1.x transformation: 3x4 row major

// FRISessionState.
enum class SessionState : std::uint8_t {
  Idle = 0,
  MonitoringWait = 1,
  MonitoringReady = 2,
  CommandingWait = 3,
  CommandingActive = 4,
};

// FRIConnectionQuality (ordered: a higher value is a better connection).
enum class Quality : std::uint8_t { Poor = 0, Fair = 1, Good = 2, Excellent = 3 };

// ClientCommandMode (ipoData.clientCommandMode): what the robot's FRI session expects the client
// to command. 1.x names value 1 POSITION and has no CARTESIAN_POSE (4): see max_client_command_mode.
enum class ClientCommandMode : std::uint8_t {
  NoCommandMode = 0,
  JointPosition = 1,
  Wrench = 2,
  Torque = 3,
  CartesianPose = 4,  // 2.x only
};

// RobotInfo enums.
enum class SafetyState : std::uint8_t { NormalOperation = 0, SafetyStopLevel0 = 1, SafetyStopLevel1 = 2, SafetyStopLevel2 = 3 };
enum class DriveState : std::uint8_t { Off = 0, Transitioning = 1, Active = 2 };
enum class OperationMode : std::uint8_t { TestMode1 = 0, TestMode2 = 1, AutomaticMode = 2 };
enum class ControlMode : std::uint8_t { Position = 0, CartesianImpedance = 1, JointImpedance = 2, NoControl = 3 };

// MessageIpoData.overlayType.
enum class OverlayType : std::uint8_t { NoOverlay = 0, Joint = 1, Cartesian = 2 };

// FriIOValue enums.
enum class IoType : std::uint8_t { Boolean = 0, Digital = 1, Analog = 2 };
enum class IoDirection : std::uint8_t { Input = 0, Output = 1 };

// The highest value of each enum above (its values are 0 .. max), what a decoder accepts (ClientCommandMode:
// 2.x; 1.x ends at 3, max_client_command_mode).
inline constexpr int kMaxSessionState = 4, kMaxQuality = 3, kMaxClientCommandMode = 4, kMaxSafetyState = 3,
                     kMaxDriveState = 2, kMaxOperationMode = 2, kMaxControlMode = 3, kMaxOverlayType = 2,
                     kMaxIoType = 2, kMaxIoDirection = 1;

// RedundancyInformation.strategy (2.x): the only two values KUKA defines.
inline constexpr int kRedundancyStrategyE1 = 0, kRedundancyStrategyNone = 4;

const char* to_string(SessionState s) noexcept;
const char* to_string(Quality q) noexcept;
const char* to_string(ClientCommandMode m) noexcept;
const char* to_string(SafetyState s) noexcept;
const char* to_string(DriveState s) noexcept;
const char* to_string(OperationMode m) noexcept;
const char* to_string(ControlMode m) noexcept;
const char* to_string(OverlayType t) noexcept;
const char* to_string(IoType t) noexcept;
const char* to_string(IoDirection d) noexcept;

// Field tags (what goes on the wire); used by the tests' independent wire writer. Where a tag
// exists only in some versions, the comment says which.
namespace tag {
// FRIMonitoringMessage (endOfMessageData: 1.x and 2.5 only)
inline constexpr int kMonHeader = 1, kMonRobotInfo = 2, kMonMonitorData = 3, kMonConnectionInfo = 4,
                     kMonIpoData = 5, kMonRequestedTransformations = 6, kMonEndOfMessageData = 15;
// MessageHeader
inline constexpr int kHdrMessageIdentifier = 1, kHdrSequenceCounter = 2, kHdrReflectedSequenceCounter = 3;
// RobotInfo
inline constexpr int kRiNumberOfJoints = 1, kRiSafetyState = 2, kRiDriveState = 5, kRiOperationMode = 6,
                     kRiControlMode = 7;
// MessageMonitorData (commandedJointPosition: 1.x only; externalForce: 2.7 only;
// measuredCartesianPose, measuredRedundancyInformation: 2.x only)
inline constexpr int kMdMeasuredJointPosition = 1, kMdMeasuredTorque = 2, kMdCommandedJointPosition = 3,
                     kMdCommandedTorque = 4, kMdExternalTorque = 5, kMdExternalForce = 6, kMdReadIORequest = 8,
                     kMdMeasuredCartesianPose = 9, kMdMeasuredRedundancyInformation = 10, kMdTimestamp = 15;
// MessageIpoData (cartesianPose, redundancyInformation: 2.x only)
inline constexpr int kIpoJointPosition = 1, kIpoCartesianPose = 2, kIpoRedundancyInformation = 3,
                     kIpoClientCommandMode = 10, kIpoOverlayType = 11, kIpoTrackingPerformance = 12;
// ConnectionInfo
inline constexpr int kCiSessionState = 1, kCiQuality = 2, kCiSendPeriod = 3, kCiReceiveMultiplier = 4;
// FRICommandMessage (endOfMessageData: 1.x and 2.5 only)
inline constexpr int kCmdHeader = 1, kCmdCommandData = 2, kCmdEndOfMessageData = 15;
// MessageCommandData (cartesianPose, redundancyInformation: 2.x only)
inline constexpr int kCdJointPosition = 1, kCdCartesianWrenchFeedForward = 2, kCdJointTorque = 3,
                     kCdCommandedTransformations = 4, kCdWriteIORequest = 5, kCdCartesianPose = 6,
                     kCdRedundancyInformation = 7;
// FriIOValue
inline constexpr int kIoName = 1, kIoType = 2, kIoDirection = 3, kIoDigitalValue = 4, kIoAnalogValue = 5;
// Transformation (1.x: name, matrix, timestamp) / QuaternionTransformation (2.x: name, element, timestamp)
inline constexpr int kTrName = 1, kTrElements = 2, kTrTimestamp = 3;
// RedundancyInformation (2.x)
inline constexpr int kRedStrategy = 1, kRedValue = 2;
// MessageEndOf (1.x, 2.5) and its Checksum
inline constexpr int kEndMessageLength = 1, kEndMessageChecksum = 2, kChecksumCrc32 = 1;
// JointValues / CartesianVector / TimeStamp
inline constexpr int kJvValue = 1, kCvElement = 1, kTsSec = 1, kTsNanosec = 2;
}  // namespace tag

}  // namespace fri
