// RobotSession: the robot side's cycle accounting, quality window, session state machine and
// command validation per state and command mode; the rules are in fri/robot_session.hpp.
#include "fri/robot_session.hpp"

#include <algorithm>
#include <cmath>

#include "enum_names.hpp"

namespace fri {

RobotInfo nominal_robot_info(ControlMode control) noexcept {
  RobotInfo r;
  r.has_safety_state = true;
  r.safety_state = SafetyState::NormalOperation;
  r.drive_state_count = kNumJoints;
  r.drive_state.fill(DriveState::Active);
  r.has_operation_mode = true;
  r.operation_mode = OperationMode::AutomaticMode;
  r.has_control_mode = true;
  r.control_mode = control;
  return r;
}

RobotSession::RobotSession(const Peer& client, const RobotSessionConfig& config) noexcept
    : config_(config), client_(client), robot_info_(config.robot_info), io_(config.io) {
  config_.quality_window = std::clamp<std::uint32_t>(config_.quality_window, 1, kMaxQualityWindow);
  config_.reflect_window = std::max<std::uint32_t>(config_.reflect_window, 1);
  io_.count = static_cast<std::uint8_t>(std::min<std::size_t>(io_.count, kMaxIoValues));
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
  has_applied_ = false;
  wait_cycles_ = silent_cycles_ = 0;
  cycle_reply_ok_ = cycle_complete_ = false;
}

void RobotSession::stop() noexcept {
  if (state_ == SessionState::CommandingActive) {
    safe_hold_ = true;
    ++counters_.safe_hold_entered;
  }
  state_ = SessionState::Idle;
  has_applied_ = false;
  commanding_requested_ = false;
}

void RobotSession::request_commanding(bool on) noexcept { commanding_requested_ = on; }

void RobotSession::safety_stop(SafetyState level) noexcept {
  robot_info_.has_safety_state = true;
  robot_info_.safety_state = level;
  if (safety_stopped_) return;
  safety_stopped_ = true;
  ++counters_.safety_stops;
  if (state_ == SessionState::CommandingActive) {
    safe_hold_ = true;
    ++counters_.safe_hold_entered;
  }
  if (state_ == SessionState::CommandingWait || state_ == SessionState::CommandingActive)
    state_ = SessionState::MonitoringWait;
  commanding_requested_ = false;
  has_applied_ = false;
}

void RobotSession::clear_safety_stop() noexcept {
  safety_stopped_ = false;
  robot_info_.safety_state = SafetyState::NormalOperation;
}

bool RobotSession::set_input(const IoValue& value) noexcept {
  IoValue* v = io_.find(value.name_view());
  if (v == nullptr || v->direction != IoDirection::Input || value.type != v->type || !io_value_consistent(value) ||
      (value.has_analog && !std::isfinite(value.analog)))
    return false;
  *v = value;
  v->direction = IoDirection::Input;
  return true;
}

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
  has_applied_ = false;
}

void RobotSession::close_cycle() noexcept {
  const std::uint8_t bad = cycle_reply_ok_ ? 0 : 1;
  counters_.bad_cycles += bad;
  window_bad_ = window_bad_ - window_[window_pos_] + bad;
  window_[window_pos_] = bad;
  window_pos_ = (window_pos_ + 1) % config_.quality_window;
  quality_ = quality_from_window();

  // COMMANDING_* --> MONITORING_WAIT when the quality drops below min_commanding_quality.
  const bool commanding = state_ == SessionState::CommandingWait || state_ == SessionState::CommandingActive;
  if (commanding && quality_ < config_.min_commanding_quality) {
    leave_commanding(false);
    return;
  }
  switch (state_) {
    case SessionState::Idle: break;
    case SessionState::MonitoringWait:
      if (quality_ >= config_.ready_quality) state_ = SessionState::MonitoringReady;
      break;
    case SessionState::MonitoringReady:
      if (quality_ < config_.ready_quality) {
        state_ = SessionState::MonitoringWait;
      } else if (commanding_requested_ && !safety_stopped_ && config_.command_mode != ClientCommandMode::NoCommandMode) {
        state_ = SessionState::CommandingWait;
        wait_cycles_ = 0;
      }
      break;
    case SessionState::CommandingWait:
      wait_cycles_ = cycle_complete_ ? wait_cycles_ + 1 : 0;
      if (wait_cycles_ >= config_.commanding_wait_cycles) {
        state_ = SessionState::CommandingActive;
        safe_hold_ = false;
        has_applied_ = false;
        silent_cycles_ = 0;
      }
      break;
    case SessionState::CommandingActive:
      silent_cycles_ = cycle_complete_ ? 0 : silent_cycles_ + 1;
      if (silent_cycles_ >= config_.timeout_cycles) leave_commanding(true);
      break;
  }
}

EncodeStatus RobotSession::build_monitoring(MonitoringData& msg, std::int64_t now_ns, std::span<std::uint8_t> out,
                                            std::size_t& len) noexcept {
  if (sent_any_) close_cycle();
  const bool commanding = state_ == SessionState::CommandingWait || state_ == SessionState::CommandingActive;
  ++counters_.cycles;
  ++sequence_;
  sent_any_ = true;
  sent_ns_ = now_ns;
  cycle_reply_ok_ = cycle_complete_ = false;
  reference_ = msg.has_ipo_joint_position ? msg.ipo_joint_position : msg.measured_joint_position;

  msg.sequence = sequence_;
  msg.reflected_sequence = have_cmd_ ? last_cmd_.sequence : 0;
  msg.session_state = state_;
  msg.quality = quality_;
  msg.send_period_ms = config_.send_period_ms;
  msg.receive_multiplier = 1;
  msg.client_command_mode = config_.command_mode;
  msg.robot_info = robot_info_;
  msg.io = io_;
  // 1.x: what the robot is commanded to. While commanding that is the client's latest accepted
  // joint position (in this commanding phase), before it the robot's own setpoint.
  msg.has_commanded_joint_position = has_commanded_joint_position(config_.version);
  msg.commanded_joint_position = commanding && have_cmd_ && last_cmd_.has_joint_position
                                     ? last_cmd_.joint_position
                                     : reference_;
  if (!has_external_force(config_.version)) msg.has_external_force = false;
  return encode_monitoring(config_.version, msg, out, len);
}

CommandResult RobotSession::check_commanding(const CommandData& c, bool& complete) const noexcept {
  const ClientCommandMode mode = config_.command_mode;
  if ((c.has_torque && mode != ClientCommandMode::Torque) || (c.has_wrench && mode != ClientCommandMode::Wrench))
    return CommandResult::RejectedMode;
  if (!c.has_joint_position) return CommandResult::RejectedPosition;
  for (std::size_t i = 0; i < kNumJoints; ++i)
    if (!(std::fabs(c.joint_position[i] - reference_[i]) <= config_.position_tolerance))
      return CommandResult::RejectedPosition;
  for (std::size_t i = 0; i < c.io.count; ++i) {
    const IoValue& w = c.io.values[i];
    const IoValue* known = io_.find(w.name_view());
    if (known == nullptr || known->direction != IoDirection::Output || w.type != known->type)
      return CommandResult::RejectedIo;
  }
  switch (mode) {
    case ClientCommandMode::Torque: complete = c.has_torque; break;
    case ClientCommandMode::JointPosition: complete = true; break;
    case ClientCommandMode::Wrench: complete = c.has_wrench; break;
    default: complete = false; break;  // NO_COMMAND_MODE, CARTESIAN_POSE: not simulated
  }
  return CommandResult::Accepted;
}

void RobotSession::apply_io(const IoList& writes) noexcept {
  for (std::size_t i = 0; i < writes.count; ++i)
    if (IoValue* v = io_.find(writes.values[i].name_view())) {
      *v = writes.values[i];
      v->direction = IoDirection::Output;
      ++counters_.io_writes_applied;
    }
}

CommandResult RobotSession::on_command(std::span<const std::uint8_t> bytes, const Peer& from, std::int64_t now_ns) noexcept {
  decoded_ = false;
  if (!(from == client_)) {
    ++counters_.foreign;
    return CommandResult::Foreign;
  }
  const DecodeStatus st = decode_command(config_.version, bytes, scratch_);
  decoded_ = st == DecodeStatus::Ok;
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
  bool complete = false;
  if (commanding) {
    const CommandResult r = check_commanding(scratch_, complete);
    if (r != CommandResult::Accepted) {
      ++(r == CommandResult::RejectedMode ? counters_.rejected_mode
         : r == CommandResult::RejectedIo ? counters_.rejected_io
                                           : counters_.rejected_position);
      return r;
    }
    if (!complete) ++counters_.incomplete;
  }

  ++counters_.commands_received;
  last_cmd_ = scratch_;
  have_cmd_ = true;
  if (age == 0 && now_ns - sent_ns_ <= config_.late_reply_ns) cycle_reply_ok_ = true;
  if (complete) cycle_complete_ = true;
  if (state_ == SessionState::CommandingActive && complete) {
    applied_ = scratch_;
    has_applied_ = true;
    apply_io(scratch_.io);
  }
  return CommandResult::Accepted;
}

namespace {
constexpr const char* kCommandResultNames[] = {"Accepted",         "Foreign",          "Malformed",    "Duplicate",
                                               "RejectedSequence", "RejectedPosition", "RejectedMode", "RejectedIo"};
}  // namespace

const char* to_string(CommandResult r) noexcept { return detail::enum_name(r, kCommandResultNames); }

}  // namespace fri
