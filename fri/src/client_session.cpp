// ClientSession: validation, peer lock, sequence/loss tracking and the answers of the FRI
// client; the rules are in fri/client_session.hpp.
#include "fri/client_session.hpp"

#include <cmath>

#include "enum_names.hpp"

namespace fri {

namespace {
bool finite(const JointArray& a) noexcept {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}
}  // namespace

DecodeStatus ClientSession::decode(std::span<const std::uint8_t> bytes) noexcept {
  if (!config_.detect_framing || detection_.done) return decode_monitoring(version_, bytes, scratch_);
  const Framing found = detect_framing(bytes);
  Version candidate = config_.version;
  if (found == Framing::LengthCrc) candidate = Version::V2_7;
  if (found == Framing::Bare && is_framed(config_.version)) candidate = Version::V2_5;
  const DecodeStatus s = decode_monitoring(candidate, bytes, scratch_);
  if (s == DecodeStatus::Ok) {
    version_ = candidate;
    detection_ = {true, found, config_.version, candidate};
  }
  return s;
}

// The sequence rules of the header (in order, duplicate, out of order, lost, late, robot restart).
// Accepted or not; on a restart the counters say so and the baseline moves.
DatagramStatus ClientSession::check_sequence(std::int64_t now_ns, bool was_lost) noexcept {
  if (!have_sequence_) return DatagramStatus::Accepted;
  const auto d = static_cast<std::int32_t>(scratch_.sequence - latest_.sequence);
  if (d == 0) {
    ++counters_.duplicate;
    return DatagramStatus::Duplicate;
  }
  if (d < 0) {
    // (b) a candidate continued by this message while still behind the baseline: the robot restarted.
    const auto from_candidate = static_cast<std::int32_t>(scratch_.sequence - candidate_seq_);
    const bool confirmed = have_candidate_ && from_candidate > 0 && from_candidate <= config_.reorder_window;
    if (!was_lost && !confirmed) {
      have_candidate_ = d < -config_.reorder_window;
      candidate_seq_ = scratch_.sequence;
      ++counters_.out_of_order;
      return DatagramStatus::OutOfOrder;
    }
    ++counters_.resyncs;  // (a) backwards after a silence, or (b) confirmed
    await_activation_ = true;
    have_candidate_ = false;
    return DatagramStatus::Accepted;
  }
  have_candidate_ = false;
  counters_.lost += static_cast<std::uint32_t>(d - 1);
  const double gap_ns = static_cast<double>(now_ns - last_arrival_ns_);
  const double period_ns = 1e6 * (latest_.send_period_ms ? latest_.send_period_ms : 1);
  if (!was_lost && gap_ns > period_ns * config_.late_factor) ++counters_.late;
  return DatagramStatus::Accepted;
}

DatagramStatus ClientSession::on_datagram(std::span<const std::uint8_t> bytes, const Peer& from, std::int64_t now_ns) noexcept {
  ++counters_.received;
  if (locked_ && !(from == robot_)) {
    ++counters_.foreign;
    return DatagramStatus::Foreign;
  }
  poll_timeout(now_ns);  // a long silence before this datagram is a loss, even if nobody polled

  last_decode_ = decode(bytes);
  if (last_decode_ != DecodeStatus::Ok) {
    ++counters_.malformed;
    ++counters_.malformed_by_reason[static_cast<std::size_t>(last_decode_)];
    return DatagramStatus::Invalid;
  }
  if (const DatagramStatus s = check_sequence(now_ns, have_sequence_ && !connected_); s != DatagramStatus::Accepted) return s;

  if (!locked_) {
    robot_ = from;
    locked_ = true;
  }
  latest_ = scratch_;
  if (latest_.session_state != SessionState::CommandingActive) await_activation_ = false;
  have_sequence_ = true;
  connected_ = true;
  answered_ = false;
  last_arrival_ns_ = now_ns;
  ++counters_.accepted;
  return DatagramStatus::Accepted;
}

bool ClientSession::poll_timeout(std::int64_t now_ns) noexcept {
  if (connected_ && now_ns - last_arrival_ns_ > config_.connection_timeout_ns) {
    connected_ = false;
    answered_ = true;  // the old message must not be answered any more
    ++counters_.connection_losses;
  }
  return have_sequence_ && !connected_;
}

const JointArray& ClientSession::hold_position() const noexcept {
  return latest_.has_ipo_joint_position ? latest_.ipo_joint_position : latest_.measured_joint_position;
}

BuildStatus ClientSession::check_command(ClientCommandMode mode, std::size_t& len) const noexcept {
  len = 0;
  if (!connected_) return BuildStatus::NoMessage;
  if (answered_) return BuildStatus::AlreadyAnswered;
  if (!may_command()) return BuildStatus::NotCommanding;
  if (command_mode() != mode) return BuildStatus::WrongCommandMode;
  return BuildStatus::Ok;
}

BuildStatus ClientSession::build_command(const JointArray& q_cmd, const JointArray& tau_cmd,
                                         std::span<std::uint8_t> out, std::size_t& len) noexcept {
  if (const BuildStatus s = check_command(ClientCommandMode::Torque, len); s != BuildStatus::Ok) return s;
  if (!finite(q_cmd) || !finite(tau_cmd)) return BuildStatus::NonFinite;
  CommandData cmd;
  cmd.has_joint_position = cmd.has_torque = true;
  cmd.joint_position = q_cmd;
  cmd.joint_torque = tau_cmd;
  const BuildStatus s = answer(cmd, out, len);
  if (s == BuildStatus::Ok) ++counters_.commands_built;
  return s;
}

BuildStatus ClientSession::build_position_command(const JointArray& q_cmd, std::span<std::uint8_t> out,
                                                  std::size_t& len) noexcept {
  if (const BuildStatus s = check_command(ClientCommandMode::JointPosition, len); s != BuildStatus::Ok) return s;
  if (!finite(q_cmd)) return BuildStatus::NonFinite;
  CommandData cmd;
  cmd.has_joint_position = true;
  cmd.joint_position = q_cmd;
  const BuildStatus s = answer(cmd, out, len);
  if (s == BuildStatus::Ok) ++counters_.position_commands_built;
  return s;
}

BuildStatus ClientSession::build_reply(std::span<std::uint8_t> out, std::size_t& len) noexcept {
  len = 0;
  if (!connected_) return BuildStatus::NoMessage;
  if (answered_) return BuildStatus::AlreadyAnswered;
  CommandData cmd;
  switch (latest_.session_state) {
    case SessionState::Idle: break;
    case SessionState::MonitoringWait:
    case SessionState::MonitoringReady:
      if ((cmd.has_joint_position = latest_.has_commanded_joint_position))  // 1.x only
        cmd.joint_position = latest_.commanded_joint_position;
      break;
    case SessionState::CommandingWait:
      cmd.has_torque = command_mode() == ClientCommandMode::Torque;      // zero torque
      cmd.has_wrench = command_mode() == ClientCommandMode::Wrench;      // zero wrench
      [[fallthrough]];
    case SessionState::CommandingActive:
      cmd.has_joint_position = true;
      cmd.joint_position = hold_position();
      break;
  }
  const BuildStatus s = answer(cmd, out, len);
  if (s == BuildStatus::Ok) ++counters_.replies_built;
  return s;
}

IoStatus ClientSession::set_output(const IoValue& value) noexcept {
  if (!have_sequence_) return IoStatus::NoMessage;
  const IoValue* known = latest_.io.find(value.name_view());
  if (known == nullptr) return IoStatus::UnknownName;
  if (known->direction != IoDirection::Output || value.direction != IoDirection::Output) return IoStatus::NotAnOutput;
  if (known->type != value.type) return IoStatus::WrongType;
  if (!io_value_consistent(value) || (value.has_analog && !std::isfinite(value.analog))) return IoStatus::InvalidValue;
  if (IoValue* staged = pending_io_.find(value.name_view())) {
    *staged = value;
    return IoStatus::Ok;
  }
  return pending_io_.add(value) ? IoStatus::Ok : IoStatus::Full;
}

BuildStatus ClientSession::answer(CommandData& cmd, std::span<std::uint8_t> out, std::size_t& len) noexcept {
  cmd.sequence = own_sequence_ + 1;
  cmd.reflected_sequence = latest_.sequence;
  cmd.io = pending_io_;
  switch (encode_command(version_, cmd, out, len)) {
    case EncodeStatus::Ok: break;
    case EncodeStatus::NonFinite: return BuildStatus::NonFinite;
    default: return BuildStatus::BufferTooSmall;
  }
  ++own_sequence_;
  answered_ = true;
  pending_io_.count = 0;
  return BuildStatus::Ok;
}

void ClientSession::reset() noexcept {
  latest_ = MonitoringData{};
  robot_ = Peer{};
  locked_ = connected_ = have_sequence_ = false;
  answered_ = true;
  await_activation_ = have_candidate_ = false;
  last_arrival_ns_ = 0;
  pending_io_.count = 0;
  version_ = config_.version;
  detection_ = FramingDetection{};
  detection_.configured = detection_.version = config_.version;
}

namespace {
// In enumerator order.
constexpr const char* kRxStatusNames[] = {"Accepted", "Foreign", "Invalid", "Duplicate", "OutOfOrder"};
constexpr const char* kBuildStatusNames[] = {"Ok", "NoMessage", "AlreadyAnswered", "NotCommanding", "WrongCommandMode",
                                             "NonFinite", "BufferTooSmall"};
constexpr const char* kIoStatusNames[] = {"Ok", "NoMessage", "UnknownName", "NotAnOutput", "WrongType", "InvalidValue",
                                          "Full"};
}  // namespace

const char* to_string(DatagramStatus s) noexcept { return detail::enum_name(s, kRxStatusNames); }

const char* to_string(BuildStatus s) noexcept { return detail::enum_name(s, kBuildStatusNames); }

const char* to_string(IoStatus s) noexcept { return detail::enum_name(s, kIoStatusNames); }

}  // namespace fri
