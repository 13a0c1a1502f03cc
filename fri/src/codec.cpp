// FRI codec: MonitoringData / CommandData <-> nanopb structs <-> bytes. The rules are in
// fri/codec.hpp. The nanopb structs are zero-initialised on the stack; nanopb works on fixed
// arrays only (no callbacks, no malloc: see fri_messages.options).
#include "fri/codec.hpp"

#include <pb_decode.h>
#include <pb_encode.h>

#include <cmath>
#include <cstring>

#include "fri_messages.pb.h"

namespace fri {

// ---- the mirror in protocol.hpp must match the generated code -------------------------------
static_assert(kMaxMonitoringMessageSize == FRIMonitoringMessage_size, "update protocol.hpp");
static_assert(kMaxCommandMessageSize == FRICommandMessage_size, "update protocol.hpp");
static_assert(kMaxMonitoringMessageSize <= 1472, "monitoring message must fit one Ethernet frame");
static_assert(sizeof(JointValues::value) / sizeof(double) == kNumJoints, "JointValues max_count");
static_assert(FRISessionState_COMMANDING_ACTIVE == static_cast<int>(SessionState::CommandingActive));
static_assert(_FRISessionState_MAX == kMaxSessionState);
static_assert(FRIConnectionQuality_EXCELLENT == static_cast<int>(Quality::Excellent));
static_assert(_FRIConnectionQuality_MAX == kMaxQuality);
static_assert(ClientCommandMode_TORQUE == static_cast<int>(ClientCommandMode::Torque));
static_assert(_ClientCommandMode_MAX == kMaxClientCommandMode);
static_assert(FRIMonitoringMessage_header_tag == tag::kMonHeader);
static_assert(FRIHeaderOnly_header_tag == tag::kMonHeader && FRICommandMessage_header_tag == tag::kCmdHeader);
static_assert(FRIMonitoringMessage_monitorData_tag == tag::kMonMonitorData);
static_assert(FRIMonitoringMessage_connectionInfo_tag == tag::kMonConnectionInfo);
static_assert(FRIMonitoringMessage_ipoData_tag == tag::kMonIpoData);
static_assert(FRIMonitoringMessage_endOfMessageData_tag == tag::kMonEndOfMessageData);
static_assert(MessageHeader_reflectedSequenceCounter_tag == tag::kHdrReflectedSequenceCounter);
static_assert(MessageMonitorData_externalTorque_tag == tag::kMdExternalTorque);
static_assert(MessageMonitorData_timestamp_tag == tag::kMdTimestamp);
static_assert(MessageIpoData_clientCommandMode_tag == tag::kIpoClientCommandMode);
static_assert(ConnectionInfo_receiveMultiplier_tag == tag::kCiReceiveMultiplier);
static_assert(MessageCommandData_jointTorque_tag == tag::kCdJointTorque);
static_assert(MessageCommandData_redundancyInformation_tag == tag::kCdRedundancyInformation);

namespace {

// nanopb stores a decoded enum varint as-is in a C enum field; read it as the integer it is.
template <class E>
int enum_value(const E& e) noexcept {
  static_assert(sizeof(E) == sizeof(int));
  int v;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

bool finite(const JointArray& a) noexcept {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

void put(const JointArray& a, bool& has, ::JointValues& jv) noexcept {
  has = true;
  jv.value_count = kNumJoints;
  for (std::size_t i = 0; i < kNumJoints; ++i) jv.value[i] = a[i];
}

bool get(const ::JointValues& jv, JointArray& a) noexcept {
  if (jv.value_count != kNumJoints) return false;
  for (std::size_t i = 0; i < kNumJoints; ++i) a[i] = jv.value[i];
  return true;
}

void put_header(std::uint32_t id, std::uint32_t seq, std::uint32_t reflected, ::MessageHeader& h) noexcept {
  h.has_messageIdentifier = h.has_sequenceCounter = h.has_reflectedSequenceCounter = true;
  h.messageIdentifier = id;
  h.sequenceCounter = seq;
  h.reflectedSequenceCounter = reflected;
}

bool header_complete(bool has_header, const ::MessageHeader& h) noexcept {
  return has_header && h.has_messageIdentifier && h.has_sequenceCounter && h.has_reflectedSequenceCounter;
}

template <class Msg>
EncodeStatus write(const pb_msgdesc_t* fields, const Msg& msg, std::span<std::uint8_t> out,
                   std::size_t max_size, std::size_t& len) noexcept {
  len = 0;
  // Encoding into a buffer of the maximum size can never run out of space; a smaller buffer
  // may still do, so try and report BufferTooSmall if nanopb stops at the end of it.
  pb_ostream_t s = pb_ostream_from_buffer(out.data(), out.size());
  if (!pb_encode(&s, fields, &msg)) return out.size() < max_size ? EncodeStatus::BufferTooSmall : EncodeStatus::Failed;
  len = s.bytes_written;
  return EncodeStatus::Ok;
}

// The header alone (all other fields skipped): MissingField / WrongIdentifier are reported
// before the full decode, so e.g. a command sent to the client is named as such.
DecodeStatus check_header(std::span<const std::uint8_t> in, std::uint32_t id) noexcept {
  ::FRIHeaderOnly h;
  pb_istream_t s = pb_istream_from_buffer(in.data(), in.size());
  if (!pb_decode(&s, FRIHeaderOnly_fields, &h)) return DecodeStatus::Malformed;
  if (!header_complete(h.has_header, h.header)) return DecodeStatus::MissingField;
  if (h.header.messageIdentifier != id) return DecodeStatus::WrongIdentifier;
  return DecodeStatus::Ok;
}

template <class Msg>
bool read(const pb_msgdesc_t* fields, std::span<const std::uint8_t> in, Msg& msg) noexcept {
  pb_istream_t s = pb_istream_from_buffer(in.data(), in.size());
  return pb_decode(&s, fields, &msg);  // pb_decode zero-initialises msg first
}

}  // namespace

// ---- monitoring -----------------------------------------------------------------------------
EncodeStatus encode_monitoring(const MonitoringData& in, std::span<std::uint8_t> out, std::size_t& len) noexcept {
  len = 0;
  if (!finite(in.measured_joint_position) || !finite(in.measured_torque) ||
      (in.has_commanded_torque && !finite(in.commanded_torque)) ||
      (in.has_external_torque && !finite(in.external_torque)) ||
      (in.has_ipo_joint_position && !finite(in.ipo_joint_position)))
    return EncodeStatus::NonFinite;

  ::FRIMonitoringMessage m = FRIMonitoringMessage_init_zero;
  m.has_header = true;
  put_header(kLbrMonitoringMessageId, in.sequence, in.reflected_sequence, m.header);

  m.has_robotInfo = true;
  m.robotInfo.has_numberOfJoints = true;
  m.robotInfo.numberOfJoints = static_cast<std::int32_t>(kNumJoints);

  m.has_monitorData = true;
  auto& md = m.monitorData;
  put(in.measured_joint_position, md.has_measuredJointPosition, md.measuredJointPosition);
  put(in.measured_torque, md.has_measuredTorque, md.measuredTorque);
  if (in.has_commanded_torque) put(in.commanded_torque, md.has_commandedTorque, md.commandedTorque);
  if (in.has_external_torque) put(in.external_torque, md.has_externalTorque, md.externalTorque);
  if (in.has_timestamp) {
    md.has_timestamp = md.timestamp.has_sec = md.timestamp.has_nanosec = true;
    md.timestamp.sec = in.timestamp_sec;
    md.timestamp.nanosec = in.timestamp_nanosec;
  }

  m.has_connectionInfo = true;
  auto& ci = m.connectionInfo;
  ci.has_sessionState = ci.has_quality = ci.has_sendPeriod = ci.has_receiveMultiplier = true;
  ci.sessionState = static_cast<::FRISessionState>(in.session_state);
  ci.quality = static_cast<::FRIConnectionQuality>(in.quality);
  ci.sendPeriod = in.send_period_ms;
  ci.receiveMultiplier = in.receive_multiplier;

  m.has_ipoData = true;
  m.ipoData.has_clientCommandMode = true;
  m.ipoData.clientCommandMode = static_cast<::ClientCommandMode>(in.client_command_mode);
  if (in.has_ipo_joint_position) put(in.ipo_joint_position, m.ipoData.has_jointPosition, m.ipoData.jointPosition);

  return write(FRIMonitoringMessage_fields, m, out, kMaxMonitoringMessageSize, len);
}

DecodeStatus decode_monitoring(std::span<const std::uint8_t> in, MonitoringData& out) noexcept {
  if (in.empty()) return DecodeStatus::Empty;
  if (in.size() > kMaxMonitoringMessageSize) return DecodeStatus::Oversized;
  if (const DecodeStatus h = check_header(in, kLbrMonitoringMessageId); h != DecodeStatus::Ok) return h;
  ::FRIMonitoringMessage m;
  if (!read(FRIMonitoringMessage_fields, in, m)) return DecodeStatus::Malformed;
  const auto& ci = m.connectionInfo;
  const auto& md = m.monitorData;
  if (!m.has_connectionInfo || !ci.has_sessionState || !ci.has_quality || !ci.has_sendPeriod ||
      !m.has_monitorData || !md.has_measuredJointPosition || !md.has_measuredTorque)
    return DecodeStatus::MissingField;

  out = MonitoringData{};
  out.sequence = m.header.sequenceCounter;
  out.reflected_sequence = m.header.reflectedSequenceCounter;
  if (m.has_robotInfo && m.robotInfo.has_numberOfJoints &&
      m.robotInfo.numberOfJoints != static_cast<std::int32_t>(kNumJoints))
    return DecodeStatus::WrongJointCount;
  bool counts_ok = get(md.measuredJointPosition, out.measured_joint_position) &&
                   get(md.measuredTorque, out.measured_torque);
  if ((out.has_commanded_torque = md.has_commandedTorque)) counts_ok = counts_ok && get(md.commandedTorque, out.commanded_torque);
  if ((out.has_external_torque = md.has_externalTorque)) counts_ok = counts_ok && get(md.externalTorque, out.external_torque);
  if ((out.has_ipo_joint_position = m.has_ipoData && m.ipoData.has_jointPosition))
    counts_ok = counts_ok && get(m.ipoData.jointPosition, out.ipo_joint_position);
  if (!counts_ok) return DecodeStatus::WrongJointCount;

  const int state = enum_value(ci.sessionState), quality = enum_value(ci.quality);
  const int mode = m.has_ipoData && m.ipoData.has_clientCommandMode ? enum_value(m.ipoData.clientCommandMode) : 0;
  if (state < 0 || state > kMaxSessionState || quality < 0 || quality > kMaxQuality || mode < 0 ||
      mode > kMaxClientCommandMode)
    return DecodeStatus::BadEnum;
  out.session_state = static_cast<SessionState>(state);
  out.quality = static_cast<Quality>(quality);
  out.client_command_mode = static_cast<ClientCommandMode>(mode);
  out.send_period_ms = ci.sendPeriod;
  out.receive_multiplier = ci.has_receiveMultiplier ? ci.receiveMultiplier : 1;
  if ((out.has_timestamp = md.has_timestamp)) {
    out.timestamp_sec = md.timestamp.sec;
    out.timestamp_nanosec = md.timestamp.nanosec;
  }

  if (!finite(out.measured_joint_position) || !finite(out.measured_torque) || !finite(out.commanded_torque) ||
      !finite(out.external_torque) || !finite(out.ipo_joint_position))
    return DecodeStatus::NonFinite;
  return DecodeStatus::Ok;
}

// ---- command --------------------------------------------------------------------------------
EncodeStatus encode_command(const CommandData& in, std::span<std::uint8_t> out, std::size_t& len) noexcept {
  len = 0;
  if ((in.has_joint_position && !finite(in.joint_position)) || (in.has_torque && !finite(in.joint_torque)))
    return EncodeStatus::NonFinite;

  ::FRICommandMessage m = FRICommandMessage_init_zero;
  m.has_header = true;
  put_header(kLbrCommandMessageId, in.sequence, in.reflected_sequence, m.header);
  if (in.has_joint_position || in.has_torque) {
    m.has_commandData = true;
    if (in.has_joint_position) put(in.joint_position, m.commandData.has_jointPosition, m.commandData.jointPosition);
    if (in.has_torque) put(in.joint_torque, m.commandData.has_jointTorque, m.commandData.jointTorque);
  }
  return write(FRICommandMessage_fields, m, out, kMaxCommandMessageSize, len);
}

DecodeStatus decode_command(std::span<const std::uint8_t> in, CommandData& out) noexcept {
  if (in.empty()) return DecodeStatus::Empty;
  if (in.size() > kMaxCommandMessageSize) return DecodeStatus::Oversized;
  if (const DecodeStatus h = check_header(in, kLbrCommandMessageId); h != DecodeStatus::Ok) return h;
  ::FRICommandMessage m;
  if (!read(FRICommandMessage_fields, in, m)) return DecodeStatus::Malformed;
  const auto& cd = m.commandData;
  const bool has_q = m.has_commandData && cd.has_jointPosition;
  const bool has_tau = m.has_commandData && cd.has_jointTorque;
  if (has_tau && !has_q) return DecodeStatus::MissingField;

  out = CommandData{};
  out.sequence = m.header.sequenceCounter;
  out.reflected_sequence = m.header.reflectedSequenceCounter;
  if ((out.has_joint_position = has_q) && !get(cd.jointPosition, out.joint_position)) return DecodeStatus::WrongJointCount;
  if ((out.has_torque = has_tau) && !get(cd.jointTorque, out.joint_torque)) return DecodeStatus::WrongJointCount;
  if (!finite(out.joint_position) || !finite(out.joint_torque)) return DecodeStatus::NonFinite;
  return DecodeStatus::Ok;
}

// ---- names ----------------------------------------------------------------------------------
const char* to_string(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::Ok: return "Ok";
    case DecodeStatus::Empty: return "Empty";
    case DecodeStatus::Oversized: return "Oversized";
    case DecodeStatus::Malformed: return "Malformed";
    case DecodeStatus::WrongIdentifier: return "WrongIdentifier";
    case DecodeStatus::MissingField: return "MissingField";
    case DecodeStatus::WrongJointCount: return "WrongJointCount";
    case DecodeStatus::NonFinite: return "NonFinite";
    case DecodeStatus::BadEnum: return "BadEnum";
  }
  return "?";
}

const char* to_string(EncodeStatus s) noexcept {
  switch (s) {
    case EncodeStatus::Ok: return "Ok";
    case EncodeStatus::BufferTooSmall: return "BufferTooSmall";
    case EncodeStatus::NonFinite: return "NonFinite";
    case EncodeStatus::Failed: return "Failed";
  }
  return "?";
}

}  // namespace fri
