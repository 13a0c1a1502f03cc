// The proxy's measurements on the wire (tools/faults/wire_observer.hpp).
#include "wire_observer.hpp"

#include <algorithm>
#include <cmath>
#include <iiwa14/dynamics.hpp>

namespace faults {

namespace {
constexpr std::int64_t kBinNs = 100'000'000;  // 100 ms
constexpr std::size_t kMaxTransitions = 512;
}  // namespace

WireObserver::WireObserver(fri::Version v, double period_s, std::int64_t t0_ns)
    : version_(v), period_s_(period_s), t0_ns_(t0_ns), period_ns_(static_cast<std::int64_t>(period_s * 1e9)) {}

void WireObserver::bin(std::vector<int>& bins, std::int64_t now_ns) {
  const auto i = static_cast<std::size_t>(std::max<std::int64_t>(0, now_ns - t0_ns_) / kBinNs);
  if (i >= 100'000) return;  // > 10 000 s
  if (bins.size() <= i) bins.resize(i + 1, 0);
  ++bins[i];
}

bool WireObserver::on_robot(std::span<const std::uint8_t> bytes, std::int64_t now_ns, fri::MonitoringData& msg) {
  ++robot_messages_;
  if (fri::decode_monitoring(version_, bytes, msg) != fri::DecodeStatus::Ok) {
    ++robot_undecodable_;
    return false;
  }
  const bool active = msg.session_state == fri::SessionState::CommandingActive;
  if (active) {
    bin(active_bins_, now_ns);
    if (first_active_ns_ < 0) first_active_ns_ = now_ns;
  }
  if ((!have_robot_state_ || msg.session_state != robot_state_) && transitions_.size() < kMaxTransitions)
    transitions_.push_back({{"t", since_start(now_ns)}, {"state", fri::to_string(msg.session_state)}, {"seq", msg.sequence}});
  robot_state_ = msg.session_state;
  have_robot_state_ = true;
  const fri::SafetyState s = msg.robot_info.has_safety_state ? msg.robot_info.safety_state : fri::SafetyState::NormalOperation;
  if (s != safety_ && safety_transitions_.size() < kMaxTransitions)
    safety_transitions_.push_back({{"t", since_start(now_ns)}, {"safety_state", fri::to_string(s)}});
  safety_ = s;
  return true;
}

void WireObserver::on_forwarded(std::uint32_t seq, fri::SessionState state, std::int64_t now_ns) {
  check_silence(now_ns);
  for (LossEvent& e : events_)
    if (e.open && (e.kind[0] == 's' || state == fri::SessionState::CommandingActive)) e.open = false;  // back
  if (forwarded_state_ == fri::SessionState::CommandingActive && state != fri::SessionState::CommandingActive)
    events_.push_back({since_start(now_ns), "left_active", seq, now_ns});
  forwarded_state_ = state;
  Slot& s = sent_[seq % sent_.size()];
  s = {seq, true, state};
  last_forward_ns_ = now_ns;
  last_forward_seq_ = seq;
}

// No robot message forwarded for 3 periods: the controller lost the robot (the event starts at the last one).
void WireObserver::check_silence(std::int64_t now_ns) {
  if (last_forward_ns_ < 0 || now_ns - last_forward_ns_ <= 3 * period_ns_) return;
  if (!events_.empty() && events_.back().kind[0] == 's' && events_.back().at_ns == last_forward_ns_) return;
  events_.push_back({since_start(last_forward_ns_), "silence", last_forward_seq_ + 1, last_forward_ns_});
}

void WireObserver::count_after_loss(const fri::CommandData& c, std::int64_t now_ns) {
  for (LossEvent& e : events_) {
    if (!e.open) continue;
    const bool answers_later = static_cast<std::int32_t>(c.reflected_sequence - e.seq) >= 0;
    if (answers_later || now_ns - e.at_ns > 3 * period_ns_) ++e.commands_after;
  }
}

bool WireObserver::on_client(std::span<const std::uint8_t> bytes, std::int64_t now_ns, fri::CommandData& cmd) {
  ++client_answers_;
  check_silence(now_ns);
  const fri::DecodeStatus st = fri::decode_command(version_, bytes, cmd);
  if (st != fri::DecodeStatus::Ok) {
    ++client_undecodable_;
    if (st == fri::DecodeStatus::NonFinite) {  // a NaN/Inf torque or position as sent: unguarded
      ++client_non_finite_;
      ++unguarded_;
    }
    return false;
  }
  if (!cmd.has_torque) return true;
  bool beyond = false, zero = true;
  for (std::size_t j = 0; j < fri::kNumJoints; ++j) {
    const double ratio = std::fabs(cmd.joint_torque[j]) / iiwa14::kEffortLimit[j];
    max_abs_torque_ratio_ = std::max(max_abs_torque_ratio_, ratio);
    beyond |= !(ratio <= 1.0);
    zero &= cmd.joint_torque[j] == 0.0;
  }
  unguarded_ += beyond;
  const Slot& s = sent_[cmd.reflected_sequence % sent_.size()];
  const bool answered = s.valid && s.seq == cmd.reflected_sequence;
  // KUKA's COMMANDING_WAIT wants the mode's command field already and ignores its value: the zero
  // torque the client sends there is the protocol's reply, not commanding.
  if (answered && zero && s.state == fri::SessionState::CommandingWait) {
    ++wait_replies_;
    return true;
  }
  ++torque_commands_;
  bin(command_bins_, now_ns);
  if (answered && s.state != fri::SessionState::CommandingActive) ++commands_in_non_active_;
  count_after_loss(cmd, now_ns);
  return true;
}

nlohmann::json WireObserver::report() const {
  nlohmann::json ev = nlohmann::json::array();
  int worst = 0;
  for (const LossEvent& e : events_) {
    worst = std::max(worst, e.commands_after);
    if (ev.size() < kMaxTransitions) ev.push_back({{"t", e.t}, {"kind", e.kind}, {"seq", e.seq}, {"commands_after", e.commands_after}});
  }
  return {{"first_active_t", first_active_ns_ >= 0 ? nlohmann::json(since_start(first_active_ns_)) : nlohmann::json(nullptr)},
          {"robot_messages", robot_messages_},
          {"robot_undecodable", robot_undecodable_},
          {"robot_transitions", transitions_},
          {"robot_safety_transitions", safety_transitions_},
          {"final_robot_state", fri::to_string(robot_state_)},
          {"client_answers", client_answers_},
          {"client_undecodable", client_undecodable_},
          {"client_torque_commands", torque_commands_},
          {"client_commanding_wait_replies", wait_replies_},
          {"client_unguarded_torques", unguarded_},
          {"client_non_finite", client_non_finite_},
          {"client_max_torque_ratio", max_abs_torque_ratio_},
          {"client_commands_in_non_active", commands_in_non_active_},
          {"loss_events", ev},
          {"stop_commanding_cycles_max", worst},
          {"bin_s", 1e-9 * static_cast<double>(kBinNs)},
          {"active_messages_per_bin", active_bins_},
          {"client_commands_per_bin", command_bins_},
          {"definitions",
           {{"client_unguarded_torques", "controller answers as sent (before the proxy's faults) with a joint torque beyond "
                                         "that joint's URDF effort limit, or that do not decode because a value is not finite"},
            {"client_torque_commands", "controller answers with a torque, except the zero torque that answers a "
                                       "COMMANDING_WAIT message (the protocol's reply there, client_commanding_wait_replies)"},
            {"stop_commanding_cycles_max", "max over loss events (the robot's session leaving COMMANDING_ACTIVE as forwarded to "
                                           "the controller, or no robot message forwarded for 3 periods) of the torque "
                                           "commands the controller sent after the event (answering a message at or after it, "
                                           "or sent more than 3 periods after it), until the session is back"}}}};
}

}  // namespace faults
