// The parts of every layout's traits and wire checks that are spelled the same in all versions,
// with the nanopb name prefix P (fri_1_15, fri_2_5, fri_2_7). Used only by codec_<version>.cpp.
#pragma once

#include <cstddef>

namespace fri::detail {

// A constant of the generated nanopb code and the value fri/protocol.hpp gives it.
struct WirePair {
  long long generated, ours;
};
// The index of the first pair that disagrees (N when all agree: a failing static_assert shows it).
template <std::size_t N>
constexpr std::size_t first_disagreement(const WirePair (&pairs)[N]) noexcept {
  std::size_t i = 0;
  while (i < N && pairs[i].generated == pairs[i].ours) ++i;
  return i;
}

}  // namespace fri::detail

// The members of the traits class of codec_layout.hpp for layout P of version V: its types, field
// descriptors and features.
#define FRI_LAYOUT_TRAITS(P, V)                                                                  \
  using Monitoring = P##_FRIMonitoringMessage;                                                   \
  using Command = P##_FRICommandMessage;                                                         \
  using HeaderOnly = P##_FRIHeaderOnly;                                                          \
  using RobotInfo = P##_RobotInfo;                                                               \
  static const pb_msgdesc_t* monitoring_fields() noexcept { return P##_FRIMonitoringMessage_fields; } \
  static const pb_msgdesc_t* command_fields() noexcept { return P##_FRICommandMessage_fields; }  \
  static const pb_msgdesc_t* header_fields() noexcept { return P##_FRIHeaderOnly_fields; }       \
  static constexpr Version kVersion = V;                                                         \
  static constexpr bool kCommandedJointPosition = has_commanded_joint_position(V);              \
  static constexpr bool kExternalForce = has_external_force(V);                                  \
  static constexpr bool kQuaternion = has_quaternion_transformations(V);                         \
  static constexpr std::size_t kTransformationElements = kQuaternion ? kQuaternionPoseSize : kTransformationMatrixSize;

// The wire contract shared by all versions (rows of a WirePair table) for layout P of version V:
// fri/protocol.hpp must agree with the generated code.
#define FRI_WIRE_COMMON(P, V)                                                                               \
  {P##_FRIMonitoringMessage_header_tag, tag::kMonHeader},                                                  \
  {P##_FRIMonitoringMessage_robotInfo_tag, tag::kMonRobotInfo},                                            \
  {P##_FRIMonitoringMessage_monitorData_tag, tag::kMonMonitorData},                                        \
  {P##_FRIMonitoringMessage_connectionInfo_tag, tag::kMonConnectionInfo},                                  \
  {P##_FRIMonitoringMessage_ipoData_tag, tag::kMonIpoData},                                                \
  {P##_FRIMonitoringMessage_requestedTransformations_tag, tag::kMonRequestedTransformations},              \
  {P##_FRIHeaderOnly_header_tag, tag::kMonHeader},                                                         \
  {P##_FRICommandMessage_header_tag, tag::kCmdHeader},                                                     \
  {P##_FRICommandMessage_commandData_tag, tag::kCmdCommandData},                                           \
  {P##_MessageHeader_messageIdentifier_tag, tag::kHdrMessageIdentifier},                                   \
  {P##_MessageHeader_sequenceCounter_tag, tag::kHdrSequenceCounter},                                       \
  {P##_MessageHeader_reflectedSequenceCounter_tag, tag::kHdrReflectedSequenceCounter},                     \
  {P##_RobotInfo_numberOfJoints_tag, tag::kRiNumberOfJoints},                                              \
  {P##_RobotInfo_safetyState_tag, tag::kRiSafetyState},                                                    \
  {P##_RobotInfo_driveState_tag, tag::kRiDriveState},                                                      \
  {P##_RobotInfo_operationMode_tag, tag::kRiOperationMode},                                                \
  {P##_RobotInfo_controlMode_tag, tag::kRiControlMode},                                                    \
  {P##_MessageMonitorData_measuredJointPosition_tag, tag::kMdMeasuredJointPosition},                       \
  {P##_MessageMonitorData_measuredTorque_tag, tag::kMdMeasuredTorque},                                     \
  {P##_MessageMonitorData_commandedTorque_tag, tag::kMdCommandedTorque},                                   \
  {P##_MessageMonitorData_externalTorque_tag, tag::kMdExternalTorque},                                     \
  {P##_MessageMonitorData_readIORequest_tag, tag::kMdReadIORequest},                                       \
  {P##_MessageMonitorData_timestamp_tag, tag::kMdTimestamp},                                               \
  {P##_MessageIpoData_jointPosition_tag, tag::kIpoJointPosition},                                          \
  {P##_MessageIpoData_clientCommandMode_tag, tag::kIpoClientCommandMode},                                  \
  {P##_MessageIpoData_overlayType_tag, tag::kIpoOverlayType},                                              \
  {P##_MessageIpoData_trackingPerformance_tag, tag::kIpoTrackingPerformance},                              \
  {P##_ConnectionInfo_sessionState_tag, tag::kCiSessionState},                                             \
  {P##_ConnectionInfo_quality_tag, tag::kCiQuality},                                                       \
  {P##_ConnectionInfo_sendPeriod_tag, tag::kCiSendPeriod},                                                 \
  {P##_ConnectionInfo_receiveMultiplier_tag, tag::kCiReceiveMultiplier},                                   \
  {P##_MessageCommandData_jointPosition_tag, tag::kCdJointPosition},                                       \
  {P##_MessageCommandData_cartesianWrenchFeedForward_tag, tag::kCdCartesianWrenchFeedForward},             \
  {P##_MessageCommandData_jointTorque_tag, tag::kCdJointTorque},                                           \
  {P##_MessageCommandData_commandedTransformations_tag, tag::kCdCommandedTransformations},                 \
  {P##_MessageCommandData_writeIORequest_tag, tag::kCdWriteIORequest},                                     \
  {P##_FriIOValue_name_tag, tag::kIoName},                                                                 \
  {P##_FriIOValue_type_tag, tag::kIoType},                                                                 \
  {P##_FriIOValue_direction_tag, tag::kIoDirection},                                                       \
  {P##_FriIOValue_digitalValue_tag, tag::kIoDigitalValue},                                                 \
  {P##_FriIOValue_analogValue_tag, tag::kIoAnalogValue},                                                   \
  {P##_JointValues_value_tag, tag::kJvValue},                                                              \
  {P##_CartesianVector_element_tag, tag::kCvElement},                                                      \
  {P##_TimeStamp_sec_tag, tag::kTsSec},                                                                    \
  {P##_TimeStamp_nanosec_tag, tag::kTsNanosec},                                                            \
  {P##_FRISessionState_COMMANDING_ACTIVE, static_cast<int>(SessionState::CommandingActive)},               \
  {P##_FRIConnectionQuality_EXCELLENT, static_cast<int>(Quality::Excellent)},                              \
  {P##_ClientCommandMode_TORQUE, static_cast<int>(ClientCommandMode::Torque)},                             \
  {P##_ClientCommandMode_WRENCH, static_cast<int>(ClientCommandMode::Wrench)},                             \
  {P##_SafetyState_SAFETY_STOP_LEVEL_2, static_cast<int>(SafetyState::SafetyStopLevel2)},                  \
  {P##_DriveState_ACTIVE, static_cast<int>(DriveState::Active)},                                           \
  {P##_OperationMode_AUTOMATIC_MODE, static_cast<int>(OperationMode::AutomaticMode)},                      \
  {P##_ControlMode_JOINT_IMPEDANCE_CONTROLMODE, static_cast<int>(ControlMode::JointImpedance)},            \
  {P##_OverlayType_CARTESIAN, static_cast<int>(OverlayType::Cartesian)},                                   \
  {P##_FriIOType_ANALOG, static_cast<int>(IoType::Analog)},                                                \
  {P##_FriIODirection_OUTPUT, static_cast<int>(IoDirection::Output)},                                      \
  {_##P##_FRISessionState_MAX, kMaxSessionState},                                                          \
  {_##P##_FRIConnectionQuality_MAX, kMaxQuality},                                                          \
  {_##P##_ClientCommandMode_MAX, max_client_command_mode(V)},                                              \
  {_##P##_SafetyState_MAX, kMaxSafetyState},                                                               \
  {_##P##_DriveState_MAX, kMaxDriveState},                                                                 \
  {_##P##_OperationMode_MAX, kMaxOperationMode},                                                           \
  {_##P##_ControlMode_MAX, kMaxControlMode},                                                               \
  {_##P##_OverlayType_MAX, kMaxOverlayType},                                                               \
  {_##P##_FriIOType_MAX, kMaxIoType},                                                                      \
  {_##P##_FriIODirection_MAX, kMaxIoDirection},                                                            \
  {sizeof(P##_FriIOValue::name), kMaxNameLength + 1},                                                      \
  {sizeof(P##_MessageMonitorData::readIORequest) / sizeof(P##_FriIOValue), kMaxIoValues},                  \
  {sizeof(P##_MessageCommandData::writeIORequest) / sizeof(P##_FriIOValue), kMaxIoValues},                 \
  {sizeof(P##_RobotInfo::driveState) / sizeof(P##_RobotInfo::driveState[0]), kNumJoints},                  \
  {sizeof(P##_FRIMonitoringMessage::requestedTransformations) /                                            \
       sizeof(P##_FRIMonitoringMessage::requestedTransformations[0]), kMaxTransformations},                \
  {sizeof(P##_MessageCommandData::commandedTransformations) /                                              \
       sizeof(P##_MessageCommandData::commandedTransformations[0]), kMaxTransformations}

// 1.15 and 2.5: the end-of-message block (tag 15).
#define FRI_WIRE_END_OF_MESSAGE(P)                                                                          \
  {P##_FRIMonitoringMessage_endOfMessageData_tag, tag::kMonEndOfMessageData},                              \
  {P##_FRICommandMessage_endOfMessageData_tag, tag::kCmdEndOfMessageData}

// 2.x: quaternion transformations, Cartesian poses, redundancy information, CARTESIAN_POSE.
#define FRI_WIRE_QUATERNION(P)                                                                              \
  {P##_QuaternionTransformation_name_tag, tag::kTrName},                                                   \
  {P##_QuaternionTransformation_element_tag, tag::kTrElements},                                            \
  {P##_QuaternionTransformation_timestamp_tag, tag::kTrTimestamp},                                         \
  {sizeof(P##_QuaternionTransformation::element) / sizeof(double), kQuaternionPoseSize},                   \
  {sizeof(P##_QuaternionTransformation::name), kMaxNameLength + 1},                                        \
  {P##_MessageMonitorData_measuredCartesianPose_tag, tag::kMdMeasuredCartesianPose},                       \
  {P##_MessageMonitorData_measuredRedundancyInformation_tag, tag::kMdMeasuredRedundancyInformation},       \
  {P##_MessageIpoData_cartesianPose_tag, tag::kIpoCartesianPose},                                          \
  {P##_MessageIpoData_redundancyInformation_tag, tag::kIpoRedundancyInformation},                          \
  {P##_MessageCommandData_cartesianPose_tag, tag::kCdCartesianPose},                                       \
  {P##_MessageCommandData_redundancyInformation_tag, tag::kCdRedundancyInformation},                       \
  {P##_RedundancyStrategy_E1, kRedundancyStrategyE1},                                                      \
  {P##_RedundancyStrategy_NONE, kRedundancyStrategyNone},                                                  \
  {P##_ClientCommandMode_JOINT_POSITION, static_cast<int>(ClientCommandMode::JointPosition)},              \
  {P##_ClientCommandMode_CARTESIAN_POSE, static_cast<int>(ClientCommandMode::CartesianPose)}
