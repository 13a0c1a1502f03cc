// Test-only protobuf wire writer, independent of nanopb and of the codec's own layout: builds FRI
// datagrams field by field from KUKA's field numbers (fri_test::tag below, literals from KUKA's SDK, not
// fri/protocol.hpp or fri/proto/, which the codec under test is generated from), so the tests can
// check the generated codec against KUKA's layout and craft messages the codec itself refuses to
// encode (missing fields, wrong counts, NaN, bad enum values, oversized names, unknown fields, bad
// frames, ...).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fri/framing.hpp"
#include "fri/version.hpp"

namespace fri_test {

// KUKA's field numbers. Source: the FRI Client SDK (C++) of each version, FRI-Client-SDK_Cpp.zip as
// published in github.com/lbr-stack/fri, branches fri-1.15 (commit 581194240a7e), fri-2.5 (8161364263e4)
// and fri-2.7 (8298a4bb3b04); the SDK ships the nanopb code generated from KUKA's FRIMessages.proto,
// not the .proto itself: src/protobuf_gen/FRIMessages.pb.h, `#define <Message>_<field>_tag N`. Each
// line names its defines (prefix <Message>_, suffix _tag left out); a number given once is the same in
// every version that has the field, the comment says where a field exists only in some versions.
namespace tag {
// FRIMonitoringMessage_: header 1, robotInfo 2, monitorData 3, connectionInfo 4, ipoData 5,
// requestedTransformations 6; endOfMessageData 15 (1.15, 2.5; not in 2.7)
inline constexpr int kMonHeader = 1, kMonRobotInfo = 2, kMonMonitorData = 3, kMonConnectionInfo = 4,
                     kMonIpoData = 5, kMonRequestedTransformations = 6, kMonEndOfMessageData = 15;
// MessageHeader_: messageIdentifier 1, sequenceCounter 2, reflectedSequenceCounter 3
inline constexpr int kHdrMessageIdentifier = 1, kHdrSequenceCounter = 2, kHdrReflectedSequenceCounter = 3;
// RobotInfo_: numberOfJoints 1, safetyState 2, driveState 5, operationMode 6, controlMode 7
inline constexpr int kRiNumberOfJoints = 1, kRiSafetyState = 2, kRiDriveState = 5, kRiOperationMode = 6,
                     kRiControlMode = 7;
// MessageMonitorData_: measuredJointPosition 1, measuredTorque 2, commandedJointPosition 3 (1.15 only),
// commandedTorque 4, externalTorque 5, externalForce 6 (2.7 only), readIORequest 8,
// measuredCartesianPose 9 and measuredRedundancyInformation 10 (2.5, 2.7), timestamp 15
inline constexpr int kMdMeasuredJointPosition = 1, kMdMeasuredTorque = 2, kMdCommandedJointPosition = 3,
                     kMdCommandedTorque = 4, kMdExternalTorque = 5, kMdExternalForce = 6, kMdReadIORequest = 8,
                     kMdMeasuredCartesianPose = 9, kMdMeasuredRedundancyInformation = 10, kMdTimestamp = 15;
// MessageIpoData_: jointPosition 1, cartesianPose 2 and redundancyInformation 3 (2.5, 2.7),
// clientCommandMode 10, overlayType 11, trackingPerformance 12
inline constexpr int kIpoJointPosition = 1, kIpoCartesianPose = 2, kIpoRedundancyInformation = 3,
                     kIpoClientCommandMode = 10, kIpoOverlayType = 11, kIpoTrackingPerformance = 12;
// ConnectionInfo_: sessionState 1, quality 2, sendPeriod 3, receiveMultiplier 4
inline constexpr int kCiSessionState = 1, kCiQuality = 2, kCiSendPeriod = 3, kCiReceiveMultiplier = 4;
// FRICommandMessage_: header 1, commandData 2; endOfMessageData 15 (1.15, 2.5; not in 2.7)
inline constexpr int kCmdHeader = 1, kCmdCommandData = 2, kCmdEndOfMessageData = 15;
// MessageCommandData_: jointPosition 1, cartesianWrenchFeedForward 2, jointTorque 3,
// commandedTransformations 4, writeIORequest 5, cartesianPose 6 and redundancyInformation 7 (2.5, 2.7)
inline constexpr int kCdJointPosition = 1, kCdCartesianWrenchFeedForward = 2, kCdJointTorque = 3,
                     kCdCommandedTransformations = 4, kCdWriteIORequest = 5, kCdCartesianPose = 6,
                     kCdRedundancyInformation = 7;
// FriIOValue_: name 1, type 2, direction 3, digitalValue 4, analogValue 5
inline constexpr int kIoName = 1, kIoType = 2, kIoDirection = 3, kIoDigitalValue = 4, kIoAnalogValue = 5;
// Transformation_ (1.15): name 1, matrix 2, timestamp 3; QuaternionTransformation_ (2.5, 2.7): name 1,
// element 2, timestamp 3
inline constexpr int kTrName = 1, kTrElements = 2, kTrTimestamp = 3;
// RedundancyInformation_ (2.5, 2.7): strategy 1, value 2
inline constexpr int kRedStrategy = 1, kRedValue = 2;
// MessageEndOf_ (1.15, 2.5): messageLength 1, messageChecksum 2; Checksum_crc32 1
inline constexpr int kEndMessageLength = 1, kEndMessageChecksum = 2, kChecksumCrc32 = 1;
// JointValues_value 1, CartesianVector_element 1, TimeStamp_: sec 1, nanosec 2
inline constexpr int kJvValue = 1, kCvElement = 1, kTsSec = 1, kTsNanosec = 2;
}  // namespace tag

// MessageHeader.messageIdentifier of KUKA's LBR messages: LBRMONITORMESSAGEID (include/friLBRState.h)
// and LBRCOMMANDMESSAGEID (include/friLBRCommand.h) of the same SDKs, the same in every version.
inline constexpr std::uint32_t kMonitoringMessageId = 0x245142;
inline constexpr std::uint32_t kCommandMessageId = 0x34001;

struct Wire {
  std::vector<std::uint8_t> b;

  Wire& raw_varint(std::uint64_t v) {
    do {
      std::uint8_t byte = v & 0x7f;
      v >>= 7;
      b.push_back(byte | (v ? 0x80 : 0));
    } while (v);
    return *this;
  }
  Wire& key(int field, int wire_type) { return raw_varint(static_cast<std::uint64_t>(field) << 3 | wire_type); }
  Wire& varint(int field, std::uint64_t v) { return key(field, 0).raw_varint(v); }
  Wire& enumv(int field, std::int64_t v) { return varint(field, static_cast<std::uint64_t>(v)); }
  Wire& dbl(int field, double v) {
    key(field, 1);
    std::uint8_t x[8];
    std::memcpy(x, &v, 8);  // little-endian host
    b.insert(b.end(), x, x + 8);
    return *this;
  }
  Wire& str(int field, const std::string& s) {
    key(field, 2).raw_varint(s.size());
    b.insert(b.end(), s.begin(), s.end());
    return *this;
  }
  Wire& sub(int field, const Wire& m) {
    key(field, 2).raw_varint(m.b.size());
    b.insert(b.end(), m.b.begin(), m.b.end());
    return *this;
  }
};

// The 2.7 frame around a message: LE length, the message, LE CRC-32 (the 2.7 SDK's
// src/protobuf/friCommandMessageEncoder.cpp: LENGTH_SIZE 4 and CHECKSUM_SIZE 4, both fixed32; the CRC
// is fri::crc32, checked against zlib's check values in test_framing.cpp).
inline std::vector<std::uint8_t> framed(const std::vector<std::uint8_t>& msg) {
  std::vector<std::uint8_t> d(msg.size() + 8);
  const auto n = static_cast<std::uint32_t>(msg.size());
  const std::uint32_t crc = fri::crc32(msg);
  for (std::size_t i = 0; i < 4; ++i) {
    d[i] = static_cast<std::uint8_t>(n >> (8 * i));
    d[4 + msg.size() + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  }
  std::copy(msg.begin(), msg.end(), d.begin() + 4);
  return d;
}
// The datagram of a message in version v: framed in 2.7 only (the 1.15 and 2.5 SDKs' encoders write the
// bare message).
inline std::vector<std::uint8_t> datagram(fri::Version v, const Wire& m) {
  return v == fri::Version::V2_7 ? framed(m.b) : m.b;
}

inline Wire joints(int n, double v0 = 0.1, double step = 0.1) {
  Wire w;
  for (int i = 0; i < n; ++i) w.dbl(tag::kJvValue, v0 + step * i);
  return w;
}

inline Wire header(std::uint32_t id, std::uint32_t seq, std::uint32_t refl) {
  Wire w;
  w.varint(tag::kHdrMessageIdentifier, id).varint(tag::kHdrSequenceCounter, seq)
      .varint(tag::kHdrReflectedSequenceCounter, refl);
  return w;
}

// One FriIOValue; type / direction < 0 leave the field out.
inline Wire io_value(const std::string& name, std::int64_t type, std::int64_t direction, bool digital,
                     std::uint64_t dvalue, bool analog, double avalue) {
  using namespace tag;
  Wire w;
  w.str(kIoName, name);
  if (type >= 0) w.enumv(kIoType, type);
  if (direction >= 0) w.enumv(kIoDirection, direction);
  if (digital) w.varint(kIoDigitalValue, dvalue);
  if (analog) w.dbl(kIoAnalogValue, avalue);
  return w;
}

// A transformation of n elements (1.x matrix of 12, 2.x quaternion pose of 7).
inline Wire transformation(const std::string& name, int n, double v0 = 0.5) {
  Wire w;
  w.str(tag::kTrName, name);
  for (int i = 0; i < n; ++i) w.dbl(tag::kTrElements, v0 + i);
  return w;
}

// What a monitoring message built by hand contains; each part can be left out or broken.
struct MonSpec {
  bool with_header = true;
  std::uint32_t id = kMonitoringMessageId;
  std::uint32_t seq = 5, refl = 3;
  bool with_connection_info = true;
  std::int64_t session_state = 4, quality = 3;
  bool with_send_period = true;
  bool with_monitor_data = true;
  int n_position = 7, n_torque = 7, n_ext_torque = 7;  // -1: field absent
  double position0 = 0.1;
  int n_ipo = 7;
  std::int64_t command_mode = 3;
  bool with_robot_info = true;
  int number_of_joints = 7;
  std::int64_t safety_state = 0, operation_mode = 2, control_mode = 2;
  int n_drive = 7;
  std::int64_t drive_state = 2;
  std::vector<Wire> io;                     // readIORequest entries
  std::vector<Wire> transformations;        // requestedTransformations entries
  std::vector<Wire> monitor_extra;          // raw fields appended to monitorData
  bool with_unknown_field = false;  // a field number the codec does not know (must be skipped)
};

inline Wire monitoring(const MonSpec& s) {
  using namespace tag;
  Wire m;
  if (s.with_header) m.sub(kMonHeader, header(s.id, s.seq, s.refl));
  if (s.with_robot_info) {
    Wire ri;
    ri.varint(kRiNumberOfJoints, static_cast<std::uint64_t>(s.number_of_joints));
    ri.enumv(kRiSafetyState, s.safety_state);
    for (int i = 0; i < s.n_drive; ++i) ri.enumv(kRiDriveState, s.drive_state);
    ri.enumv(kRiOperationMode, s.operation_mode).enumv(kRiControlMode, s.control_mode);
    m.sub(kMonRobotInfo, ri);
  }
  if (s.with_monitor_data) {
    Wire md;
    if (s.n_position >= 0) md.sub(kMdMeasuredJointPosition, joints(s.n_position, s.position0));
    if (s.n_torque >= 0) md.sub(kMdMeasuredTorque, joints(s.n_torque, 1.0));
    if (s.n_ext_torque >= 0) md.sub(kMdExternalTorque, joints(s.n_ext_torque, -1.0));
    for (const Wire& io : s.io) md.sub(kMdReadIORequest, io);
    Wire ts;
    ts.varint(kTsSec, 12).varint(kTsNanosec, 345);
    md.sub(kMdTimestamp, ts);
    for (const Wire& x : s.monitor_extra) md.b.insert(md.b.end(), x.b.begin(), x.b.end());
    m.sub(kMonMonitorData, md);
  }
  if (s.with_connection_info) {
    Wire ci;
    ci.enumv(kCiSessionState, s.session_state).enumv(kCiQuality, s.quality);
    if (s.with_send_period) ci.varint(kCiSendPeriod, 1);
    ci.varint(kCiReceiveMultiplier, 1);
    m.sub(kMonConnectionInfo, ci);
  }
  Wire ipo;
  if (s.n_ipo >= 0) ipo.sub(kIpoJointPosition, joints(s.n_ipo, s.position0));
  ipo.enumv(kIpoClientCommandMode, s.command_mode);
  m.sub(kMonIpoData, ipo);
  for (const Wire& t : s.transformations) m.sub(kMonRequestedTransformations, t);
  if (s.with_unknown_field) m.varint(14, 99);
  return m;
}

struct CmdSpec {
  bool with_header = true;
  std::uint32_t id = kCommandMessageId;
  std::uint32_t seq = 8, refl = 5;
  int n_position = 7, n_torque = 7;  // -1: absent
  int n_wrench = -1;
  double position0 = 0.1, torque0 = 2.0;
  std::vector<Wire> io;              // writeIORequest entries
  std::vector<Wire> transformations; // commandedTransformations entries
};

inline Wire command(const CmdSpec& s) {
  using namespace tag;
  Wire m;
  if (s.with_header) m.sub(kCmdHeader, header(s.id, s.seq, s.refl));
  Wire cd;
  if (s.n_position >= 0) cd.sub(kCdJointPosition, joints(s.n_position, s.position0));
  if (s.n_wrench >= 0) {
    Wire w;
    for (int i = 0; i < s.n_wrench; ++i) w.dbl(kCvElement, 1.0 + i);
    cd.sub(kCdCartesianWrenchFeedForward, w);
  }
  if (s.n_torque >= 0) cd.sub(kCdJointTorque, joints(s.n_torque, s.torque0));
  for (const Wire& t : s.transformations) cd.sub(kCdCommandedTransformations, t);
  for (const Wire& io : s.io) cd.sub(kCdWriteIORequest, io);
  m.sub(kCmdCommandData, cd);
  return m;
}

}  // namespace fri_test
