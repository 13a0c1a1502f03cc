// The FRI protocol constants in one place: message identifiers, enum values, sizes and tag
// numbers of fri/proto/fri_messages.proto, mirrored for C++ code that must not see nanopb.
//
// Rules: these values are the wire contract. codec.cpp static_asserts every one of them against
// the generated nanopb header, so a change of the .proto or .options file that is not mirrored
// here fails the build.
#pragma once

#include <cstddef>
#include <cstdint>

namespace fri {

inline constexpr std::size_t kNumJoints = 7;  // LBR iiwa: 7 values in every JointValues

// Message identifiers (MessageHeader.messageIdentifier).
inline constexpr std::uint32_t kLbrMonitoringMessageId = 0x245142;  // robot -> client
inline constexpr std::uint32_t kLbrCommandMessageId = 0x34001;      // client -> robot

// Maximum encoded sizes (nanopb FRIMonitoringMessage_size / FRICommandMessage_size with the
// bounds of fri_messages.options). A datagram longer than this is rejected as Oversized. Both fit
// one Ethernet frame (1472 bytes of UDP payload), so no IP fragmentation.
inline constexpr std::size_t kMaxMonitoringMessageSize = 1402;
inline constexpr std::size_t kMaxCommandMessageSize = 950;
inline constexpr std::size_t kMaxDatagramSize =
    kMaxMonitoringMessageSize > kMaxCommandMessageSize ? kMaxMonitoringMessageSize : kMaxCommandMessageSize;

// FRISessionState.
enum class SessionState : std::uint8_t {
  Idle = 0,
  MonitoringWait = 1,
  MonitoringReady = 2,
  CommandingWait = 3,
  CommandingActive = 4,
};
inline constexpr int kMaxSessionState = 4;

// FRIConnectionQuality (ordered: a higher value is a better connection).
enum class Quality : std::uint8_t { Poor = 0, Fair = 1, Good = 2, Excellent = 3 };
inline constexpr int kMaxQuality = 3;

// ClientCommandMode.
enum class ClientCommandMode : std::uint8_t {
  NoCommandMode = 0,
  JointPosition = 1,
  Wrench = 2,
  Torque = 3,
  CartesianPose = 4,
};
inline constexpr int kMaxClientCommandMode = 4;

const char* to_string(SessionState s) noexcept;
const char* to_string(Quality q) noexcept;
const char* to_string(ClientCommandMode m) noexcept;

// Field tags (what goes on the wire); used by the tests' independent wire writer.
namespace tag {
// FRIMonitoringMessage
inline constexpr int kMonHeader = 1, kMonRobotInfo = 2, kMonMonitorData = 3, kMonConnectionInfo = 4,
                     kMonIpoData = 5, kMonRequestedTransformations = 6, kMonEndOfMessageData = 15;
// MessageHeader
inline constexpr int kHdrMessageIdentifier = 1, kHdrSequenceCounter = 2, kHdrReflectedSequenceCounter = 3;
// MessageMonitorData
inline constexpr int kMdMeasuredJointPosition = 1, kMdMeasuredTorque = 2, kMdCommandedJointPosition = 3,
                     kMdCommandedTorque = 4, kMdExternalTorque = 5, kMdReadIORequest = 8,
                     kMdMeasuredCartesianPose = 9, kMdMeasuredRedundancyInformation = 10, kMdTimestamp = 15;
// MessageIpoData
inline constexpr int kIpoJointPosition = 1, kIpoCartesianPose = 2, kIpoRedundancyInformation = 3,
                     kIpoClientCommandMode = 10, kIpoOverlayType = 11, kIpoTrackingPerformance = 12;
// ConnectionInfo
inline constexpr int kCiSessionState = 1, kCiQuality = 2, kCiSendPeriod = 3, kCiReceiveMultiplier = 4;
// RobotInfo
inline constexpr int kRiNumberOfJoints = 1;
// FRICommandMessage
inline constexpr int kCmdHeader = 1, kCmdCommandData = 2, kCmdEndOfMessageData = 15;
// MessageCommandData
inline constexpr int kCdJointPosition = 1, kCdCartesianWrenchFeedForward = 2, kCdJointTorque = 3,
                     kCdCommandedTransformations = 4, kCdWriteIORequest = 5, kCdCartesianPose = 6,
                     kCdRedundancyInformation = 7;
// JointValues / TimeStamp
inline constexpr int kJvValue = 1, kTsSec = 1, kTsNanosec = 2;
}  // namespace tag

}  // namespace fri
