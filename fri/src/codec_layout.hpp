// The codec of one FRI layout as a template over its generated nanopb types: a traits class L
// (defined in codec_<version>.cpp) names the types, field descriptors and features of the
// layout. Version-specific parts are `if constexpr` on those features, so an instance touches only
// the fields its layout has. Rules and check order: fri/codec.hpp. Bare messages only (framing:
// codec.cpp). The nanopb structs are value-initialised (zero) on the stack; no heap.
#pragma once

#include <pb_decode.h>
#include <pb_encode.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "codec_detail.hpp"

namespace fri::detail {

// nanopb stores a decoded enum varint as-is in a C enum field; read it as the integer it is.
template <class E>
int enum_int(const E& e) noexcept {
  static_assert(sizeof(E) == sizeof(int));
  int v;
  std::memcpy(&v, &e, sizeof v);
  return v;
}
constexpr bool in_range(int v, int max) noexcept { return v >= 0 && v <= max; }
template <class E>
bool enum_ok(E e, int max) noexcept {
  return in_range(static_cast<int>(e), max);
}

inline bool finite_n(const double* p, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}
template <std::size_t N>
bool finite(const std::array<double, N>& a) noexcept {
  return finite_n(a.data(), N);
}

// A repeated double of fixed count (nanopb: a count and an array of max_count): JointValues.value,
// CartesianVector.element.
template <std::size_t N, std::size_t M>
void put_values(const std::array<double, N>& a, bool& has, pb_size_t& count, double (&values)[M]) noexcept {
  static_assert(M == N, "max_count of the repeated field");
  has = true;
  count = N;
  std::copy(a.begin(), a.end(), values);
}
template <std::size_t N, std::size_t M>
bool get_values(pb_size_t count, const double (&values)[M], std::array<double, N>& a) noexcept {
  static_assert(M == N, "max_count of the repeated field");
  if (count != N) return false;
  std::copy(values, values + N, a.begin());
  return true;
}
template <class JV> void put_joints(const JointArray& a, bool& has, JV& jv) noexcept { put_values(a, has, jv.value_count, jv.value); }
template <class JV> bool get_joints(const JV& jv, JointArray& a) noexcept { return get_values(jv.value_count, jv.value, a); }
template <class CV> void put_wrench(const Wrench& w, bool& has, CV& cv) noexcept { put_values(w, has, cv.element_count, cv.element); }
template <class CV> bool get_wrench(const CV& cv, Wrench& w) noexcept { return get_values(cv.element_count, cv.element, w); }

template <class PbIo>
void put_io(const IoValue& in, PbIo& out) noexcept {
  static_assert(sizeof(out.name) == kMaxNameLength + 1, "FriIOValue.name max_size");
  std::memcpy(out.name, in.name.data(), sizeof out.name);
  out.name[kMaxNameLength] = '\0';
  out.type = static_cast<decltype(out.type)>(in.type);
  out.direction = static_cast<decltype(out.direction)>(in.direction);
  out.has_digitalValue = in.has_digital;
  out.digitalValue = in.digital;
  out.has_analogValue = in.has_analog;
  out.analogValue = in.analog;
}
template <class PbIo>
void get_io(const PbIo& in, IoValue& out) noexcept {  // enums checked by the caller
  out = IoValue{};
  std::memcpy(out.name.data(), in.name, sizeof in.name);
  out.name.back() = '\0';
  out.type = static_cast<IoType>(enum_int(in.type));
  out.direction = static_cast<IoDirection>(enum_int(in.direction));
  out.has_digital = in.has_digitalValue;
  out.digital = in.digitalValue;
  out.has_analog = in.has_analogValue;
  out.analog = in.analogValue;
}
template <class PbIo>
bool io_enums_ok(const PbIo& v) noexcept {
  return in_range(enum_int(v.type), kMaxIoType) && in_range(enum_int(v.direction), kMaxIoDirection);
}
inline bool io_list_ok(const IoList& l) noexcept {
  if (l.count > kMaxIoValues) return false;
  for (std::size_t i = 0; i < l.count; ++i)
    if (!io_value_consistent(l.values[i])) return false;
  return true;
}
inline bool io_list_finite(const IoList& l) noexcept {
  for (std::size_t i = 0; i < l.count && i < kMaxIoValues; ++i)
    if (l.values[i].has_analog && !std::isfinite(l.values[i].analog)) return false;
  return true;
}

template <class H>
void put_header(std::uint32_t id, std::uint32_t seq, std::uint32_t reflected, H& h) noexcept {
  h.messageIdentifier = id;
  h.sequenceCounter = seq;
  h.reflectedSequenceCounter = reflected;
}

template <class Msg>
DecodeStatus read(const pb_msgdesc_t* fields, std::span<const std::uint8_t> in, Msg& msg) noexcept {
  pb_istream_t s = pb_istream_from_buffer(in.data(), in.size());
  if (pb_decode(&s, fields, &msg)) return DecodeStatus::Ok;  // pb_decode zero-initialises msg first
  return nanopb_decode_failure(PB_GET_ERROR(&s));
}

template <class Msg>
EncodeStatus write(const pb_msgdesc_t* fields, const Msg& msg, std::span<std::uint8_t> out, std::size_t budget,
                   std::size_t& len) noexcept {
  len = 0;
  const std::size_t cap = std::min(out.size(), budget);
  pb_ostream_t s = pb_ostream_from_buffer(out.data(), cap);
  if (pb_encode(&s, fields, &msg)) {
    len = s.bytes_written;
    return EncodeStatus::Ok;
  }
  std::size_t need = 0;
  if (!pb_get_encoded_size(&need, fields, &msg)) return EncodeStatus::Failed;
  if (need > budget) return EncodeStatus::TooLarge;
  return need > cap ? EncodeStatus::BufferTooSmall : EncodeStatus::Failed;
}

template <class L>
struct Codec {
  // ---- transformations, Cartesian poses, redundancy: decoded, checked, not carried ----------
  template <class Tr>
  static const double* tr_values(const Tr& t, std::size_t& n) noexcept {
    if constexpr (L::kQuaternion) {
      n = t.element_count;
      return t.element;
    } else {
      n = t.matrix_count;
      return t.matrix;
    }
  }
  template <class Tr>
  static bool tr_count_ok(const Tr& t) noexcept {
    std::size_t n = 0;
    tr_values(t, n);
    return n == L::kTransformationElements;
  }
  template <class Tr>
  static bool tr_finite(const Tr& t) noexcept {
    std::size_t n = 0;
    const double* v = tr_values(t, n);
    return finite_n(v, n);
  }
  // The Cartesian pose and redundancy information of ipoData or commandData (2.x), where present.
  template <class S>
  static bool pose_finite(const S& s) noexcept {
    return (!s.has_cartesianPose || tr_finite(s.cartesianPose)) &&
           (!s.has_redundancyInformation || std::isfinite(s.redundancyInformation.value));
  }
  template <class R>
  static bool redundancy_enum_ok(bool has, const R& r) noexcept {
    const int s = enum_int(r.strategy);
    return !has || s == kRedundancyStrategyE1 || s == kRedundancyStrategyNone;
  }

  static DecodeStatus check_header(std::span<const std::uint8_t> in, std::uint32_t id) noexcept {
    typename L::HeaderOnly h{};
    if (const DecodeStatus s = read(L::header_fields(), in, h); s != DecodeStatus::Ok)
      return s == DecodeStatus::FieldTooLarge ? DecodeStatus::Malformed : s;
    return h.header.messageIdentifier == id ? DecodeStatus::Ok : DecodeStatus::WrongIdentifier;
  }
  // A monitoring or command message: the header first (its message identifier), then the whole message.
  template <class Msg>
  static DecodeStatus read_message(std::span<const std::uint8_t> in, Msg& m) noexcept {
    constexpr bool kCommand = std::is_same_v<Msg, typename L::Command>;
    const std::uint32_t id = kCommand ? kLbrCommandMessageId : kLbrMonitoringMessageId;
    if (const DecodeStatus h = check_header(in, id); h != DecodeStatus::Ok) return h;
    return read(kCommand ? L::command_fields() : L::monitoring_fields(), in, m);
  }

  // ---- monitoring -------------------------------------------------------------------------------
  static EncodeStatus validate(const MonitoringData& in) noexcept {
    const RobotInfo& ri = in.robot_info;
    const bool enums = enum_ok(in.session_state, kMaxSessionState) && enum_ok(in.quality, kMaxQuality) &&
                       enum_ok(in.client_command_mode, max_client_command_mode(L::kVersion)) &&
                       enum_ok(ri.safety_state, kMaxSafetyState) && enum_ok(ri.operation_mode, kMaxOperationMode) &&
                       enum_ok(ri.control_mode, kMaxControlMode) && enum_ok(in.overlay_type, kMaxOverlayType);
    bool drives = ri.drive_state_count == 0 || ri.drive_state_count == kNumJoints;
    for (std::size_t i = 0; drives && i < ri.drive_state_count; ++i) drives = enum_ok(ri.drive_state[i], kMaxDriveState);
    const bool layout = (!in.has_commanded_joint_position || L::kCommandedJointPosition) &&
                        (!in.has_external_force || L::kExternalForce);
    return enums && drives && layout && io_list_ok(in.io) ? EncodeStatus::Ok : EncodeStatus::InvalidField;
  }

  static bool finite_in(const MonitoringData& in) noexcept {
    return finite(in.measured_joint_position) && finite(in.measured_torque) &&
           (!in.has_commanded_joint_position || finite(in.commanded_joint_position)) &&
           (!in.has_commanded_torque || finite(in.commanded_torque)) &&
           (!in.has_external_torque || finite(in.external_torque)) &&
           (!in.has_external_force || finite(in.external_force)) &&
           (!in.has_ipo_joint_position || finite(in.ipo_joint_position)) &&
           (!in.has_tracking_performance || std::isfinite(in.tracking_performance)) && io_list_finite(in.io);
  }

  static void put_robot_info(const RobotInfo& in, typename L::RobotInfo& ri) noexcept {
    ri.has_numberOfJoints = true;
    ri.numberOfJoints = static_cast<std::int32_t>(kNumJoints);
    ri.has_safetyState = in.has_safety_state;
    ri.safetyState = static_cast<decltype(ri.safetyState)>(in.safety_state);
    ri.driveState_count = in.drive_state_count;
    for (std::size_t i = 0; i < in.drive_state_count; ++i)
      ri.driveState[i] = static_cast<std::remove_reference_t<decltype(ri.driveState[0])>>(in.drive_state[i]);
    ri.has_operationMode = in.has_operation_mode;
    ri.operationMode = static_cast<decltype(ri.operationMode)>(in.operation_mode);
    ri.has_controlMode = in.has_control_mode;
    ri.controlMode = static_cast<decltype(ri.controlMode)>(in.control_mode);
  }

  static EncodeStatus encode_monitoring(const MonitoringData& in, std::span<std::uint8_t> out, std::size_t budget,
                                        std::size_t& len) noexcept {
    len = 0;
    if (!finite_in(in)) return EncodeStatus::NonFinite;
    if (const EncodeStatus v = validate(in); v != EncodeStatus::Ok) return v;
    typename L::Monitoring m{};
    put_header(kLbrMonitoringMessageId, in.sequence, in.reflected_sequence, m.header);
    m.has_robotInfo = true;
    put_robot_info(in.robot_info, m.robotInfo);

    m.has_monitorData = true;
    auto& md = m.monitorData;
    put_joints(in.measured_joint_position, md.has_measuredJointPosition, md.measuredJointPosition);
    put_joints(in.measured_torque, md.has_measuredTorque, md.measuredTorque);
    if constexpr (L::kCommandedJointPosition)
      if (in.has_commanded_joint_position)
        put_joints(in.commanded_joint_position, md.has_commandedJointPosition, md.commandedJointPosition);
    if (in.has_commanded_torque) put_joints(in.commanded_torque, md.has_commandedTorque, md.commandedTorque);
    if (in.has_external_torque) put_joints(in.external_torque, md.has_externalTorque, md.externalTorque);
    if constexpr (L::kExternalForce)
      if (in.has_external_force) put_wrench(in.external_force, md.has_externalForce, md.externalForce);
    md.readIORequest_count = in.io.count;
    for (std::size_t i = 0; i < in.io.count; ++i) put_io(in.io.values[i], md.readIORequest[i]);
    if ((md.has_timestamp = in.has_timestamp)) {
      md.timestamp.sec = in.timestamp_sec;
      md.timestamp.nanosec = in.timestamp_nanosec;
    }

    m.has_connectionInfo = true;
    auto& ci = m.connectionInfo;
    ci.sessionState = static_cast<decltype(ci.sessionState)>(in.session_state);
    ci.quality = static_cast<decltype(ci.quality)>(in.quality);
    ci.has_sendPeriod = ci.has_receiveMultiplier = true;
    ci.sendPeriod = in.send_period_ms;
    ci.receiveMultiplier = in.receive_multiplier;

    m.has_ipoData = true;
    auto& ipo = m.ipoData;
    if (in.has_ipo_joint_position) put_joints(in.ipo_joint_position, ipo.has_jointPosition, ipo.jointPosition);
    ipo.has_clientCommandMode = true;
    ipo.clientCommandMode = static_cast<decltype(ipo.clientCommandMode)>(in.client_command_mode);
    ipo.has_overlayType = in.has_overlay_type;
    ipo.overlayType = static_cast<decltype(ipo.overlayType)>(in.overlay_type);
    ipo.has_trackingPerformance = in.has_tracking_performance;
    ipo.trackingPerformance = in.tracking_performance;
    return write(L::monitoring_fields(), m, out, budget, len);
  }

  // Counts of everything in the message: joints (WrongJointCount), then elements.
  static DecodeStatus monitoring_counts(const typename L::Monitoring& m, MonitoringData& out) noexcept {
    const auto& md = m.monitorData;
    const auto& ri = m.robotInfo;
    if (m.has_robotInfo && ri.has_numberOfJoints && ri.numberOfJoints != static_cast<std::int32_t>(kNumJoints))
      return DecodeStatus::WrongJointCount;
    if (m.has_robotInfo && ri.driveState_count != 0 && ri.driveState_count != kNumJoints)
      return DecodeStatus::WrongJointCount;
    bool ok = get_joints(md.measuredJointPosition, out.measured_joint_position) &&
              get_joints(md.measuredTorque, out.measured_torque);
    if constexpr (L::kCommandedJointPosition)
      if ((out.has_commanded_joint_position = md.has_commandedJointPosition))
        ok = ok && get_joints(md.commandedJointPosition, out.commanded_joint_position);
    if ((out.has_commanded_torque = md.has_commandedTorque)) ok = ok && get_joints(md.commandedTorque, out.commanded_torque);
    if ((out.has_external_torque = md.has_externalTorque)) ok = ok && get_joints(md.externalTorque, out.external_torque);
    if ((out.has_ipo_joint_position = m.has_ipoData && m.ipoData.has_jointPosition))
      ok = ok && get_joints(m.ipoData.jointPosition, out.ipo_joint_position);
    if (!ok) return DecodeStatus::WrongJointCount;

    bool elems = true;
    if constexpr (L::kExternalForce)
      if ((out.has_external_force = md.has_externalForce)) elems = get_wrench(md.externalForce, out.external_force);
    for (std::size_t i = 0; i < m.requestedTransformations_count; ++i)
      elems = elems && tr_count_ok(m.requestedTransformations[i]);
    if constexpr (L::kQuaternion) {
      if (md.has_measuredCartesianPose) elems = elems && tr_count_ok(md.measuredCartesianPose);
      if (m.has_ipoData && m.ipoData.has_cartesianPose) elems = elems && tr_count_ok(m.ipoData.cartesianPose);
    }
    return elems ? DecodeStatus::Ok : DecodeStatus::WrongElementCount;
  }

  static DecodeStatus monitoring_enums(const typename L::Monitoring& m, MonitoringData& out) noexcept {
    const auto& ci = m.connectionInfo;
    const auto& ri = m.robotInfo;
    const auto& ipo = m.ipoData;
    const int state = enum_int(ci.sessionState), quality = enum_int(ci.quality);
    const int mode = m.has_ipoData && ipo.has_clientCommandMode ? enum_int(ipo.clientCommandMode) : 0;
    const int overlay = m.has_ipoData && ipo.has_overlayType ? enum_int(ipo.overlayType) : 0;
    bool ok = in_range(state, kMaxSessionState) && in_range(quality, kMaxQuality) &&
              in_range(mode, max_client_command_mode(L::kVersion)) && in_range(overlay, kMaxOverlayType);
    if (m.has_robotInfo) {
      ok = ok && (!ri.has_safetyState || in_range(enum_int(ri.safetyState), kMaxSafetyState)) &&
           (!ri.has_operationMode || in_range(enum_int(ri.operationMode), kMaxOperationMode)) &&
           (!ri.has_controlMode || in_range(enum_int(ri.controlMode), kMaxControlMode));
      for (std::size_t i = 0; i < ri.driveState_count; ++i) ok = ok && in_range(enum_int(ri.driveState[i]), kMaxDriveState);
    }
    for (std::size_t i = 0; i < m.monitorData.readIORequest_count; ++i) ok = ok && io_enums_ok(m.monitorData.readIORequest[i]);
    if constexpr (L::kQuaternion)
      ok = ok && redundancy_enum_ok(m.monitorData.has_measuredRedundancyInformation, m.monitorData.measuredRedundancyInformation) &&
           redundancy_enum_ok(m.has_ipoData && ipo.has_redundancyInformation, ipo.redundancyInformation);
    if (!ok) return DecodeStatus::BadEnum;

    out.session_state = static_cast<SessionState>(state);
    out.quality = static_cast<Quality>(quality);
    out.client_command_mode = static_cast<ClientCommandMode>(mode);
    out.has_overlay_type = m.has_ipoData && ipo.has_overlayType;
    out.overlay_type = static_cast<OverlayType>(overlay);
    RobotInfo& r = out.robot_info;
    if (m.has_robotInfo) {
      r.has_safety_state = ri.has_safetyState;
      r.safety_state = static_cast<SafetyState>(enum_int(ri.safetyState));
      r.drive_state_count = static_cast<std::uint8_t>(ri.driveState_count);
      for (std::size_t i = 0; i < ri.driveState_count; ++i) r.drive_state[i] = static_cast<DriveState>(enum_int(ri.driveState[i]));
      r.has_operation_mode = ri.has_operationMode;
      r.operation_mode = static_cast<OperationMode>(enum_int(ri.operationMode));
      r.has_control_mode = ri.has_controlMode;
      r.control_mode = static_cast<ControlMode>(enum_int(ri.controlMode));
    }
    return DecodeStatus::Ok;
  }

  static bool monitoring_uncarried_finite(const typename L::Monitoring& m) noexcept {
    bool ok = true;
    for (std::size_t i = 0; i < m.requestedTransformations_count; ++i) ok = ok && tr_finite(m.requestedTransformations[i]);
    if constexpr (L::kQuaternion) {
      const auto& md = m.monitorData;
      ok = ok && (!md.has_measuredCartesianPose || tr_finite(md.measuredCartesianPose)) &&
           (!md.has_measuredRedundancyInformation || std::isfinite(md.measuredRedundancyInformation.value)) &&
           pose_finite(m.ipoData);
    }
    return ok;
  }

  static DecodeStatus decode_monitoring(std::span<const std::uint8_t> in, MonitoringData& out) noexcept {
    typename L::Monitoring m{};
    if (const DecodeStatus s = read_message(in, m); s != DecodeStatus::Ok) return s;
    const auto& ci = m.connectionInfo;
    const auto& md = m.monitorData;
    if (!m.has_connectionInfo || !ci.has_sendPeriod || !m.has_monitorData || !md.has_measuredJointPosition ||
        !md.has_measuredTorque)
      return DecodeStatus::MissingField;

    out = MonitoringData{};
    if (const DecodeStatus s = monitoring_counts(m, out); s != DecodeStatus::Ok) return s;
    if (const DecodeStatus s = monitoring_enums(m, out); s != DecodeStatus::Ok) return s;
    out.io.count = static_cast<std::uint8_t>(md.readIORequest_count);
    for (std::size_t i = 0; i < md.readIORequest_count; ++i) get_io(md.readIORequest[i], out.io.values[i]);
    if (!io_list_ok(out.io)) return DecodeStatus::BadIoValue;

    out.sequence = m.header.sequenceCounter;
    out.reflected_sequence = m.header.reflectedSequenceCounter;
    out.send_period_ms = ci.sendPeriod;
    out.receive_multiplier = ci.has_receiveMultiplier ? ci.receiveMultiplier : 1;
    if ((out.has_timestamp = md.has_timestamp)) {
      out.timestamp_sec = md.timestamp.sec;
      out.timestamp_nanosec = md.timestamp.nanosec;
    }
    out.has_tracking_performance = m.has_ipoData && m.ipoData.has_trackingPerformance;
    out.tracking_performance = m.ipoData.trackingPerformance;
    if (!finite_in(out) || !monitoring_uncarried_finite(m)) return DecodeStatus::NonFinite;
    return DecodeStatus::Ok;
  }

  // ---- command ----------------------------------------------------------------------------------
  static EncodeStatus encode_command(const CommandData& in, std::span<std::uint8_t> out, std::size_t budget,
                                     std::size_t& len) noexcept {
    len = 0;
    if ((in.has_joint_position && !finite(in.joint_position)) || (in.has_torque && !finite(in.joint_torque)) ||
        (in.has_wrench && !finite(in.wrench)) || !io_list_finite(in.io))
      return EncodeStatus::NonFinite;
    if (!io_list_ok(in.io)) return EncodeStatus::InvalidField;
    typename L::Command m{};
    put_header(kLbrCommandMessageId, in.sequence, in.reflected_sequence, m.header);
    auto& cd = m.commandData;
    if (in.has_joint_position) put_joints(in.joint_position, cd.has_jointPosition, cd.jointPosition);
    if (in.has_torque) put_joints(in.joint_torque, cd.has_jointTorque, cd.jointTorque);
    if (in.has_wrench) put_wrench(in.wrench, cd.has_cartesianWrenchFeedForward, cd.cartesianWrenchFeedForward);
    cd.writeIORequest_count = in.io.count;
    for (std::size_t i = 0; i < in.io.count; ++i) put_io(in.io.values[i], cd.writeIORequest[i]);
    m.has_commandData = in.has_joint_position || in.has_torque || in.has_wrench || in.io.count > 0;
    return write(L::command_fields(), m, out, budget, len);
  }

  static DecodeStatus command_checks(const typename L::Command& m) noexcept {
    const auto& cd = m.commandData;
    bool elems = !cd.has_cartesianWrenchFeedForward || cd.cartesianWrenchFeedForward.element_count == kCartesianVectorSize;
    for (std::size_t i = 0; i < cd.commandedTransformations_count; ++i) elems = elems && tr_count_ok(cd.commandedTransformations[i]);
    if constexpr (L::kQuaternion)
      if (cd.has_cartesianPose) elems = elems && tr_count_ok(cd.cartesianPose);
    if (!elems) return DecodeStatus::WrongElementCount;
    bool enums = true;
    for (std::size_t i = 0; i < cd.writeIORequest_count; ++i) enums = enums && io_enums_ok(cd.writeIORequest[i]);
    if constexpr (L::kQuaternion) enums = enums && redundancy_enum_ok(cd.has_redundancyInformation, cd.redundancyInformation);
    if (!enums) return DecodeStatus::BadEnum;
    return DecodeStatus::Ok;
  }

  static bool command_uncarried_finite(const typename L::Command& m) noexcept {
    const auto& cd = m.commandData;
    bool ok = true;
    for (std::size_t i = 0; i < cd.commandedTransformations_count; ++i) ok = ok && tr_finite(cd.commandedTransformations[i]);
    if constexpr (L::kQuaternion)
      ok = ok && pose_finite(cd);
    return ok;
  }

  static DecodeStatus decode_command(std::span<const std::uint8_t> in, CommandData& out) noexcept {
    typename L::Command m{};
    if (const DecodeStatus s = read_message(in, m); s != DecodeStatus::Ok) return s;
    const auto& cd = m.commandData;
    const bool has_q = m.has_commandData && cd.has_jointPosition;
    const bool has_tau = m.has_commandData && cd.has_jointTorque;
    if (has_tau && !has_q) return DecodeStatus::MissingField;

    out = CommandData{};
    out.sequence = m.header.sequenceCounter;
    out.reflected_sequence = m.header.reflectedSequenceCounter;
    if ((out.has_joint_position = has_q) && !get_joints(cd.jointPosition, out.joint_position))
      return DecodeStatus::WrongJointCount;
    if ((out.has_torque = has_tau) && !get_joints(cd.jointTorque, out.joint_torque)) return DecodeStatus::WrongJointCount;
    if (const DecodeStatus s = command_checks(m); s != DecodeStatus::Ok) return s;
    if ((out.has_wrench = m.has_commandData && cd.has_cartesianWrenchFeedForward))
      get_wrench(cd.cartesianWrenchFeedForward, out.wrench);
    out.io.count = static_cast<std::uint8_t>(cd.writeIORequest_count);
    for (std::size_t i = 0; i < cd.writeIORequest_count; ++i) get_io(cd.writeIORequest[i], out.io.values[i]);
    if (!io_list_ok(out.io)) return DecodeStatus::BadIoValue;
    if (!finite(out.joint_position) || !finite(out.joint_torque) || !finite(out.wrench) || !io_list_finite(out.io) ||
        !command_uncarried_finite(m))
      return DecodeStatus::NonFinite;
    return DecodeStatus::Ok;
  }

  static constexpr LayoutCodec table() noexcept {
    return {&encode_monitoring, &decode_monitoring, &encode_command, &decode_command};
  }
};

}  // namespace fri::detail
