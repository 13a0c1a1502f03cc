// RobotSession: the robot side's cycle accounting, quality window, session state machine and
// command validation; the rules are in fri/robot_session.hpp.
#include "fri/robot_session.hpp"

#include <algorithm>
#include <cmath>

namespace fri {

RobotSession::RobotSession(const Peer& client, const RobotConfig& config) noexcept : config_(config), client_(client) {
  config_.quality_window = std::clamp<std::uint32_t>(config_.quality_window, 1, kMaxQualityWindow);
  config_.reflect_window = std::max<std::uint32_t>(config_.reflect_window, 1);
  start();  // fills the quality window and the cycle state ...
  state_ = SessionState::Idle;  // ... but a session begins IDLE
  commanding_requested_ = false;
}

void RobotSession::start() noexcept {
  state_ = SessionState::MonitoringWait;
  window_.fill(1);
  window_pos_ = 0;
  window_bad_ = config_.quality_window;
  quality_ = Quality::Poor;
  commanding_requested_ = config_.auto_commanding;
  has_torque_ = false;
  wait_cycles_ = silent_cycles_ = 0;
  cycle_reply_ok_ = cycle_position_ok_ = cycle_torque_ok_ = false;
}

void RobotSession::stop() noexcept {
  if (state_ == SessionState::CommandingActive) {
    safe_hold_ = true;
    ++counters_.safe_hold_entered;
  }
  state_ = SessionState::Idle;
  has_torque_ = false;
  commanding_requested_ = false;
}

void RobotSession::request_commanding(bool on) noexcept { commanding_requested_ = on; }

Quality RobotSession::quality_from_window() const noexcept {
  const std::uint64_t permille = 1000ull * window_bad_ / config_.quality_window;
  if (permille <= config_.excellent_max_bad_permille) return Quality::Excellent;
  if (permille <= config_.good_max_bad_permille) return Quality::Good;
  if (permille <= config_.fair_max_bad_permille) return Quality::Fair;
  return Quality::Poor;
}

void RobotSession::leave_commanding(bool timeout) noexcept {
  if (state_ == SessionState::CommandingActive) {
    safe_hold_ = true;
    ++counters_.safe_hold_entered;
  }
  ++(timeout ? counters_.timeouts : counters_.quality_drops);
  state_ = SessionState::MonitoringWait;
  commanding_requested_ = false;
  has_torque_ = false;
}

void RobotSession::close_cycle() noexcept {
  const std::uint8_t bad = cycle_reply_ok_ ? 0 : 1;
  counters_.bad_cycles += bad;
  window_bad_ = window_bad_ - window_[window_pos_] + bad;
  window_[window_pos_] = bad;
  window_pos_ = (window_pos_ + 1) % config_.quality_window;
  quality_ = quality_from_window();

  switch (state_) {
    case SessionState::Idle: break;
    case SessionState::MonitoringWait:
      if (quality_ >= config_.ready_quality) state_ = SessionState::MonitoringReady;
      break;
    case SessionState::MonitoringReady:
      if (quality_ < config_.ready_quality) {
        state_ = SessionState::MonitoringWait;
      } else if (commanding_requested_) {
        state_ = SessionState::CommandingWait;
        wait_cycles_ = 0;
      }
      break;
    case SessionState::CommandingWait:
      if (quality_ < config_.min_commanding_quality) {
        leave_commanding(false);
        break;
      }
      wait_cycles_ = cycle_position_ok_ ? wait_cycles_ + 1 : 0;
      if (wait_cycles_ >= config_.commanding_wait_cycles) {
        state_ = SessionState::CommandingActive;
        safe_hold_ = false;
        has_torque_ = false;
        silent_cycles_ = 0;
      }
      break;
    case SessionState::CommandingActive:
      if (quality_ < config_.min_commanding_quality) {
        leave_commanding(false);
        break;
      }
      silent_cycles_ = cycle_torque_ok_ ? 0 : silent_cycles_ + 1;
      if (silent_cycles_ >= config_.timeout_cycles) leave_commanding(true);
      break;
  }
}

EncodeStatus RobotSession::build_monitoring(MonitoringData& msg, std::int64_t now_ns, std::span<std::uint8_t> out,
                                            std::size_t& len) noexcept {
  if (sent_any_) close_cycle();
  ++counters_.cycles;
  ++sequence_;
  sent_any_ = true;
  sent_ns_ = now_ns;
  cycle_reply_ok_ = cycle_position_ok_ = cycle_torque_ok_ = false;
  measured_ = msg.measured_joint_position;

  msg.sequence = sequence_;
  msg.reflected_sequence = have_cmd_ ? last_cmd_.sequence : 0;
  msg.session_state = state_;
  msg.quality = quality_;
  msg.send_period_ms = config_.send_period_ms;
  msg.receive_multiplier = 1;
  msg.client_command_mode = config_.command_mode;
  return encode_monitoring(msg, out, len);
}

CommandResult RobotSession::on_command(std::span<const std::uint8_t> bytes, const Peer& from, std::int64_t now_ns) noexcept {
  if (!(from == client_)) {
    ++counters_.foreign;
    return CommandResult::Foreign;
  }
  const DecodeStatus st = decode_command(bytes, scratch_);
  if (st != DecodeStatus::Ok) {
    ++counters_.malformed;
    ++counters_.malformed_by_reason[static_cast<std::size_t>(st)];
    return CommandResult::Malformed;
  }
  if (have_cmd_ && scratch_.sequence == last_cmd_.sequence) {
    ++counters_.duplicate;
    return CommandResult::Duplicate;
  }
  const std::uint32_t age = sequence_ - scratch_.reflected_sequence;  // 0 = the open cycle
  if (!sent_any_ || age >= config_.reflect_window) {
    ++counters_.rejected_sequence;
    return CommandResult::RejectedSequence;
  }
  const bool commanding = state_ == SessionState::CommandingWait || state_ == SessionState::CommandingActive;
  bool position_ok = scratch_.has_joint_position || !commanding;
  if (scratch_.has_joint_position)
    for (std::size_t i = 0; i < kNumJoints; ++i)
      position_ok = position_ok && std::fabs(scratch_.joint_position[i] - measured_[i]) <= config_.position_tolerance;
  if (!position_ok) {
    ++counters_.rejected_position;
    return CommandResult::RejectedPosition;
  }

  ++counters_.commands_received;
  last_cmd_ = scratch_;
  have_cmd_ = true;
  if (age == 0 && now_ns - sent_ns_ <= config_.late_reply_ns) cycle_reply_ok_ = true;
  if (scratch_.has_joint_position) cycle_position_ok_ = true;
  if (state_ == SessionState::CommandingActive && scratch_.has_torque) {
    cycle_torque_ok_ = true;
    torque_ = scratch_.joint_torque;
    has_torque_ = true;
  }
  return CommandResult::Accepted;
}

const char* to_string(CommandResult r) noexcept {
  switch (r) {
    case CommandResult::Accepted: return "Accepted";
    case CommandResult::Foreign: return "Foreign";
    case CommandResult::Malformed: return "Malformed";
    case CommandResult::Duplicate: return "Duplicate";
    case CommandResult::RejectedSequence: return "RejectedSequence";
    case CommandResult::RejectedPosition: return "RejectedPosition";
  }
  return "?";
}

}  // namespace fri
