// The parts of every layout's traits and wire checks that are spelled the same in all versions,
// with the nanopb name prefix P (fri_1_15, fri_2_5, fri_2_7). Used only by codec_<version>.cpp.
#pragma once

// Types and field descriptors of layout P, for the traits class of codec_layout.hpp.
#define FRI_LAYOUT_TYPES(P)                                                                      \
  using Monitoring = P##_FRIMonitoringMessage;                                                   \
  using Command = P##_FRICommandMessage;                                                         \
  using HeaderOnly = P##_FRIHeaderOnly;                                                          \
  using RobotInfo = P##_RobotInfo;                                                               \
  static const pb_msgdesc_t* monitoring_fields() noexcept { return P##_FRIMonitoringMessage_fields; } \
  static const pb_msgdesc_t* command_fields() noexcept { return P##_FRICommandMessage_fields; }  \
  static const pb_msgdesc_t* header_fields() noexcept { return P##_FRIHeaderOnly_fields; }

// The wire contract shared by all versions: fri/protocol.hpp must agree with the generated code.
#define FRI_LAYOUT_COMMON_ASSERTS(P)                                                                   \
  static_assert(P##_FRIMonitoringMessage_header_tag == tag::kMonHeader &&                              \
                P##_FRIMonitoringMessage_robotInfo_tag == tag::kMonRobotInfo &&                        \
                P##_FRIMonitoringMessage_monitorData_tag == tag::kMonMonitorData &&                    \
                P##_FRIMonitoringMessage_connectionInfo_tag == tag::kMonConnectionInfo &&              \
                P##_FRIMonitoringMessage_ipoData_tag == tag::kMonIpoData &&                            \
                P##_FRIMonitoringMessage_requestedTransformations_tag == tag::kMonRequestedTransformations); \
  static_assert(P##_FRIHeaderOnly_header_tag == tag::kMonHeader && P##_FRICommandMessage_header_tag == tag::kCmdHeader && \
                P##_FRICommandMessage_commandData_tag == tag::kCmdCommandData);                        \
  static_assert(P##_MessageHeader_messageIdentifier_tag == tag::kHdrMessageIdentifier &&               \
                P##_MessageHeader_sequenceCounter_tag == tag::kHdrSequenceCounter &&                   \
                P##_MessageHeader_reflectedSequenceCounter_tag == tag::kHdrReflectedSequenceCounter);  \
  static_assert(P##_RobotInfo_numberOfJoints_tag == tag::kRiNumberOfJoints &&                          \
                P##_RobotInfo_safetyState_tag == tag::kRiSafetyState &&                                \
                P##_RobotInfo_driveState_tag == tag::kRiDriveState &&                                  \
                P##_RobotInfo_operationMode_tag == tag::kRiOperationMode &&                            \
                P##_RobotInfo_controlMode_tag == tag::kRiControlMode);                                 \
  static_assert(P##_MessageMonitorData_measuredJointPosition_tag == tag::kMdMeasuredJointPosition &&   \
                P##_MessageMonitorData_measuredTorque_tag == tag::kMdMeasuredTorque &&                 \
                P##_MessageMonitorData_commandedTorque_tag == tag::kMdCommandedTorque &&               \
                P##_MessageMonitorData_externalTorque_tag == tag::kMdExternalTorque &&                 \
                P##_MessageMonitorData_readIORequest_tag == tag::kMdReadIORequest &&                   \
                P##_MessageMonitorData_timestamp_tag == tag::kMdTimestamp);                            \
  static_assert(P##_MessageIpoData_jointPosition_tag == tag::kIpoJointPosition &&                      \
                P##_MessageIpoData_clientCommandMode_tag == tag::kIpoClientCommandMode &&              \
                P##_MessageIpoData_overlayType_tag == tag::kIpoOverlayType &&                          \
                P##_MessageIpoData_trackingPerformance_tag == tag::kIpoTrackingPerformance);           \
  static_assert(P##_ConnectionInfo_sessionState_tag == tag::kCiSessionState &&                         \
                P##_ConnectionInfo_quality_tag == tag::kCiQuality &&                                   \
                P##_ConnectionInfo_sendPeriod_tag == tag::kCiSendPeriod &&                             \
                P##_ConnectionInfo_receiveMultiplier_tag == tag::kCiReceiveMultiplier);                \
  static_assert(P##_MessageCommandData_jointPosition_tag == tag::kCdJointPosition &&                   \
                P##_MessageCommandData_cartesianWrenchFeedForward_tag == tag::kCdCartesianWrenchFeedForward && \
                P##_MessageCommandData_jointTorque_tag == tag::kCdJointTorque &&                       \
                P##_MessageCommandData_commandedTransformations_tag == tag::kCdCommandedTransformations && \
                P##_MessageCommandData_writeIORequest_tag == tag::kCdWriteIORequest);                  \
  static_assert(P##_FriIOValue_name_tag == tag::kIoName && P##_FriIOValue_type_tag == tag::kIoType &&  \
                P##_FriIOValue_direction_tag == tag::kIoDirection &&                                   \
                P##_FriIOValue_digitalValue_tag == tag::kIoDigitalValue &&                             \
                P##_FriIOValue_analogValue_tag == tag::kIoAnalogValue);                                \
  static_assert(P##_JointValues_value_tag == tag::kJvValue && P##_CartesianVector_element_tag == tag::kCvElement && \
                P##_TimeStamp_sec_tag == tag::kTsSec && P##_TimeStamp_nanosec_tag == tag::kTsNanosec); \
  static_assert(P##_FRISessionState_COMMANDING_ACTIVE == static_cast<int>(SessionState::CommandingActive) && \
                _##P##_FRISessionState_MAX == kMaxSessionState);                                       \
  static_assert(P##_FRIConnectionQuality_EXCELLENT == static_cast<int>(Quality::Excellent) &&          \
                _##P##_FRIConnectionQuality_MAX == kMaxQuality);                                       \
  static_assert(P##_ClientCommandMode_TORQUE == static_cast<int>(ClientCommandMode::Torque) &&         \
                P##_ClientCommandMode_WRENCH == static_cast<int>(ClientCommandMode::Wrench));          \
  static_assert(P##_SafetyState_SAFETY_STOP_LEVEL_2 == static_cast<int>(SafetyState::SafetyStopLevel2) && \
                _##P##_SafetyState_MAX == kMaxSafetyState);                                            \
  static_assert(P##_DriveState_ACTIVE == static_cast<int>(DriveState::Active) && _##P##_DriveState_MAX == kMaxDriveState); \
  static_assert(P##_OperationMode_AUTOMATIC_MODE == static_cast<int>(OperationMode::AutomaticMode) &&  \
                _##P##_OperationMode_MAX == kMaxOperationMode);                                        \
  static_assert(P##_ControlMode_JOINT_IMPEDANCE_CONTROLMODE == static_cast<int>(ControlMode::JointImpedance) && \
                _##P##_ControlMode_MAX == kMaxControlMode);                                            \
  static_assert(P##_OverlayType_CARTESIAN == static_cast<int>(OverlayType::Cartesian) && _##P##_OverlayType_MAX == kMaxOverlayType); \
  static_assert(P##_FriIOType_ANALOG == static_cast<int>(IoType::Analog) && _##P##_FriIOType_MAX == kMaxIoType); \
  static_assert(P##_FriIODirection_OUTPUT == static_cast<int>(IoDirection::Output) &&                  \
                _##P##_FriIODirection_MAX == kMaxIoDirection);                                         \
  static_assert(sizeof(P##_FriIOValue::name) == kMaxNameLength + 1 &&                                  \
                sizeof(P##_MessageMonitorData::readIORequest) / sizeof(P##_FriIOValue) == kMaxIoValues && \
                sizeof(P##_MessageCommandData::writeIORequest) / sizeof(P##_FriIOValue) == kMaxIoValues && \
                sizeof(P##_RobotInfo::driveState) / sizeof(P##_RobotInfo::driveState[0]) == kNumJoints); \
  static_assert(sizeof(P##_FRIMonitoringMessage::requestedTransformations) /                           \
                        sizeof(P##_FRIMonitoringMessage::requestedTransformations[0]) == kMaxTransformations && \
                sizeof(P##_MessageCommandData::commandedTransformations) /                             \
                        sizeof(P##_MessageCommandData::commandedTransformations[0]) == kMaxTransformations)
