// Test-only protobuf wire writer, independent of nanopb: builds FRI datagrams field by field
// from the tag numbers in fri/protocol.hpp, so the tests can check the generated codec against
// KUKA's layout and craft messages the codec itself refuses to encode (missing fields, wrong
// counts, NaN, bad enum values, oversized names, unknown fields, bad frames, ...).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fri/framing.hpp"
#include "fri/protocol.hpp"
#include "fri/version.hpp"

namespace fri_test {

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

// The 2.7 frame around a message: LE length, the message, LE CRC-32.
inline std::vector<std::uint8_t> framed(const std::vector<std::uint8_t>& msg) {
  std::vector<std::uint8_t> d(msg.size() + fri::kFrameOverhead);
  const auto n = static_cast<std::uint32_t>(msg.size());
  const std::uint32_t crc = fri::crc32(msg);
  for (std::size_t i = 0; i < 4; ++i) {
    d[i] = static_cast<std::uint8_t>(n >> (8 * i));
    d[4 + msg.size() + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  }
  std::copy(msg.begin(), msg.end(), d.begin() + 4);
  return d;
}
// The datagram of a message in version v.
inline std::vector<std::uint8_t> datagram(fri::Version v, const Wire& m) { return fri::is_framed(v) ? framed(m.b) : m.b; }

inline Wire joints(int n, double v0 = 0.1, double step = 0.1) {
  Wire w;
  for (int i = 0; i < n; ++i) w.dbl(fri::tag::kJvValue, v0 + step * i);
  return w;
}

inline Wire header(std::uint32_t id, std::uint32_t seq, std::uint32_t refl) {
  Wire w;
  w.varint(fri::tag::kHdrMessageIdentifier, id).varint(fri::tag::kHdrSequenceCounter, seq)
      .varint(fri::tag::kHdrReflectedSequenceCounter, refl);
  return w;
}

// One FriIOValue; type / direction < 0 leave the field out.
inline Wire io_value(const std::string& name, std::int64_t type, std::int64_t direction, bool digital,
                     std::uint64_t dvalue, bool analog, double avalue) {
  using namespace fri::tag;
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
  w.str(fri::tag::kTrName, name);
  for (int i = 0; i < n; ++i) w.dbl(fri::tag::kTrElements, v0 + i);
  return w;
}

// What a monitoring message built by hand contains; each part can be left out or broken.
struct MonSpec {
  bool with_header = true;
  std::uint32_t id = fri::kLbrMonitoringMessageId;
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
  using namespace fri::tag;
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
  std::uint32_t id = fri::kLbrCommandMessageId;
  std::uint32_t seq = 8, refl = 5;
  int n_position = 7, n_torque = 7;  // -1: absent
  int n_wrench = -1;
  double position0 = 0.1, torque0 = 2.0;
  std::vector<Wire> io;              // writeIORequest entries
  std::vector<Wire> transformations; // commandedTransformations entries
};

inline Wire command(const CmdSpec& s) {
  using namespace fri::tag;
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
