// What iiwa-fault-proxy measures on the wire between the robot and the controller (tools/faults):
//  * every answer of the controller as it sent it (before the proxy's faults): torque commands (not the
//    zero torque answering COMMANDING_WAIT, which the protocol asks for and the robot ignores), the
//    ones with a joint torque beyond that joint's limit (URDF effort; the command guard's box) or that
//    do not decode as non-finite (unguarded), the ones answering a robot message that was not
//    COMMANDING_ACTIVE;
//  * loss events: the robot's session leaving COMMANDING_ACTIVE as forwarded to the controller, and a
//    silence (no robot message forwarded for 3 send periods); per event the torque commands the
//    controller sent after it (answering a message at or after the event, or sent more than 3 periods
//    after it): the controller's "cycles of commanding after losing the robot";
//  * the robot's session states as the robot sent them (transitions with times), its safety state, and
//    per 100 ms bin the robot's COMMANDING_ACTIVE messages and the controller's torque commands (from
//    which the campaign judges recovery).
// Times are s since the proxy started.
#pragma once

#include <array>
#include <cstdint>
#include <fri/codec.hpp>
#include <nlohmann/json.hpp>
#include <span>
#include <vector>

namespace faults {

class WireObserver {
 public:
  WireObserver(fri::Version v, double period_s, std::int64_t t0_ns);

  // A robot message as the robot sent it; false if it does not decode (then `msg` is unchanged).
  bool on_robot(std::span<const std::uint8_t> bytes, std::int64_t now_ns, fri::MonitoringData& msg);
  // A robot message put on the wire to the controller (sequence as the controller sees it).
  void on_forwarded(std::uint32_t seq, fri::SessionState state, std::int64_t now_ns);
  // The controller's answer as it sent it; false if it does not decode (then `cmd` is unchanged).
  bool on_client(std::span<const std::uint8_t> bytes, std::int64_t now_ns, fri::CommandData& cmd);

  double since_start(std::int64_t ns) const { return 1e-9 * static_cast<double>(ns - t0_ns_); }
  bool seen_active() const { return first_active_ns_ >= 0; }
  // The robot's latest message (as it sent it) was COMMANDING_ACTIVE.
  bool robot_active() const { return robot_state_ == fri::SessionState::CommandingActive; }
  std::int64_t first_active_ns() const { return first_active_ns_; }
  nlohmann::json report() const;

 private:
  struct Slot {
    std::uint32_t seq = 0;
    bool valid = false;
    fri::SessionState state = fri::SessionState::Idle;
  };
  struct LossEvent {
    double t;
    const char* kind;        // left_active, silence
    std::uint32_t seq;       // first sequence the event covers
    std::int64_t at_ns;
    int commands_after = 0;
    bool open = true;
  };
  void bin(std::vector<int>& bins, std::int64_t now_ns);
  void check_silence(std::int64_t now_ns);
  void count_after_loss(const fri::CommandData& c, std::int64_t now_ns);

  fri::Version version_;
  double period_s_;
  std::int64_t t0_ns_, period_ns_;
  std::int64_t first_active_ns_ = -1;
  std::array<Slot, 8192> sent_{};  // forwarded messages by sequence (as the controller sees them)
  fri::SessionState robot_state_ = fri::SessionState::Idle;
  bool have_robot_state_ = false;
  fri::SafetyState safety_ = fri::SafetyState::NormalOperation;
  std::vector<nlohmann::json> transitions_, safety_transitions_;
  fri::SessionState forwarded_state_ = fri::SessionState::Idle;
  std::int64_t last_forward_ns_ = -1;
  std::uint32_t last_forward_seq_ = 0;
  std::vector<LossEvent> events_;
  std::vector<int> active_bins_, command_bins_;
  std::uint64_t robot_messages_ = 0, robot_undecodable_ = 0;
  std::uint64_t client_answers_ = 0, client_undecodable_ = 0, client_non_finite_ = 0;
  std::uint64_t torque_commands_ = 0, wait_replies_ = 0, unguarded_ = 0, commands_in_non_active_ = 0;
  double max_abs_torque_ratio_ = 0.0;  // max over commands and joints of |tau| / effort limit
};

}  // namespace faults
