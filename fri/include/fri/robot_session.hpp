// RobotSession: the KUKA controller's side of the exchange (for iiwa-robot-sim), without sockets.
// Each robot cycle calls build_monitoring once (the cycle boundary) and sends the bytes to the
// client; every datagram received from the client goes to on_command.
//
// Version (RobotSessionConfig::version): the layout and framing of both directions. What the session
// sends as KUKA's controller does: robot info (safety state, one drive state per joint, operation
// and control mode: set_robot_info), the configured IO values (RobotSessionConfig::io, up to 10; inputs
// changed with set_input, outputs by the client's writeIORequest in COMMANDING_ACTIVE), the client
// command mode, and in 1.x commandedJointPosition: the position the robot is commanded to, i.e.
// the client's last accepted joint position while commanding, else the ipo position (the measured
// one if the caller gives no ipo position). externalForce goes out in 2.7 only.
//
// Cycle rule: build_monitoring first closes the previous cycle k (the one whose monitoring
// message had sequence k): the cycle is *good* iff a valid reply reflecting k arrived before
// this call and within late_reply_ns of k's send time. Good/bad enters a sliding window of
// quality_window cycles (unfilled slots count as bad: quality starts POOR and needs a full
// window of replies to reach EXCELLENT). Then the state machine and the timeout run, then the
// next message (sequence k+1, the new state and quality) is encoded.
//
// Quality from the bad fraction b of the window (documented thresholds, RobotSessionConfig):
//   b <= 1 %  EXCELLENT,  b <= 5 %  GOOD,  b <= 15 %  FAIR,  otherwise POOR.
//
// State machine (evaluated at each cycle boundary):
//   IDLE             -- start() -->                  MONITORING_WAIT
//   MONITORING_WAIT  -- quality >= ready_quality --> MONITORING_READY
//   MONITORING_READY -- quality <  ready_quality --> MONITORING_WAIT
//                    -- commanding requested, quality >= ready_quality and a command mode other
//                       than NO_COMMAND_MODE --> COMMANDING_WAIT
//   COMMANDING_WAIT  -- commanding_wait_cycles consecutive cycles with a complete command (below)
//                       --> COMMANDING_ACTIVE (safe hold cleared)
//   COMMANDING_*     -- quality < min_commanding_quality --> MONITORING_WAIT (drop)
//   COMMANDING_ACTIVE-- timeout_cycles consecutive cycles without a complete command -->
//                       MONITORING_WAIT (timeout)
//   any              -- stop() --> IDLE
//   COMMANDING_*     -- safety_stop() --> MONITORING_WAIT (the robot's safety controller stopped the
//                       arm: robot info reports the safety state, `safety_stops`; no COMMANDING_WAIT
//                       until clear_safety_stop(), i.e. the stop is acknowledged)
//   A drop or timeout out of COMMANDING_ACTIVE (or stop() while in it) enters safe hold: the robot
//   falls back to its damped hold, never to an old torque. Any drop out of COMMANDING_* clears the
//   commanding request: the robot program must request_commanding(true) again (auto_commanding
//   only makes start() request it).
//
// Command rule (on_command), in this order: from the client peer (else `foreign`), decodes in
// the version (else `malformed`, per DecodeStatus), not a repeat of the last accepted client
// sequence (`duplicate`), reflects one of the last reflect_window monitoring sequences sent (else
// `rejected_sequence`). Then by state -- what KUKA's controller checks, as far as its public
// client SDK shows (fri/README.md, "What the robot checks"):
//   IDLE, MONITORING_*  nothing more: the command data is not used. KUKA's 1.x client echoes
//                       commandedJointPosition, its 2.x client sends the header only; neither
//                       is compared with the measured position.
//   COMMANDING_*        a torque only in TORQUE mode and a wrench only in WRENCH mode (else
//                       `rejected_mode`); a joint position within position_tolerance of the
//                       robot's reference position (the ipo position of the open cycle, else the
//                       measured one) in every joint (else `rejected_position`); IO writes only
//                       to configured OUTPUTs of the same type (else `rejected_io`).
//                       *Complete* = what the mode requires: TORQUE position + torque,
//                       JOINT_POSITION position, WRENCH position + wrench (CARTESIAN_POSE is not
//                       simulated: never complete). An accepted command that is not complete is
//                       counted `incomplete`: it keeps the connection quality, it does not
//                       advance COMMANDING_WAIT and in COMMANDING_ACTIVE it is no command (timeout).
// Accepted commands count in `commands_received`. In COMMANDING_ACTIVE a complete command becomes
// the applied command until the next one, a timeout or a drop: torque_command() (TORQUE mode) /
// position_command() (JOINT_POSITION mode), and its IO writes are applied.
// noexcept, no heap, no locks; not thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fri/codec.hpp"
#include "fri/messages.hpp"
#include "fri/peer.hpp"

namespace fri {

inline constexpr std::uint32_t kMaxQualityWindow = 1024;

// A robot ready to move: NORMAL_OPERATION, every drive ACTIVE, AUTOMATIC_MODE, `control` mode.
RobotInfo nominal_robot_info(ControlMode control = ControlMode::JointImpedance) noexcept;

struct RobotSessionConfig {
  Version version = Version::V1_15;             // layout and framing of both directions
  std::uint32_t send_period_ms = 1;
  std::uint32_t quality_window = 100;           // cycles (1 .. kMaxQualityWindow)
  std::int64_t late_reply_ns = 800'000;         // reply later than this after its message = bad
  std::uint32_t excellent_max_bad_permille = 10;
  std::uint32_t good_max_bad_permille = 50;
  std::uint32_t fair_max_bad_permille = 150;
  Quality ready_quality = Quality::Good;        // needed for MONITORING_READY and COMMANDING_WAIT
  Quality min_commanding_quality = Quality::Fair;
  std::uint32_t commanding_wait_cycles = 10;
  std::uint32_t timeout_cycles = 5;             // cycles without a complete command in ACTIVE -> safe hold
  std::uint32_t reflect_window = 4;             // accepted reflected sequences: the last n sent
  double position_tolerance = 0.05;             // rad per joint, |q_cmd - q_reference| while commanding
  bool auto_commanding = true;                  // start() also requests commanding
  ClientCommandMode command_mode = ClientCommandMode::Torque;
  RobotInfo robot_info = nominal_robot_info();  // sent in every message (set_robot_info changes it)
  IoList io{};                                  // the IO values configured for the FRI session
};

struct RobotCounters {
  std::uint64_t cycles = 0;              // build_monitoring calls
  std::uint64_t commands_received = 0;   // accepted commands
  std::uint64_t malformed = 0;           // decode failed (sum of malformed_by_reason)
  std::array<std::uint64_t, kNumDecodeStatus> malformed_by_reason{};
  std::uint64_t foreign = 0;
  std::uint64_t duplicate = 0;
  std::uint64_t rejected_sequence = 0;
  std::uint64_t rejected_position = 0;
  std::uint64_t rejected_mode = 0;       // a torque / wrench the command mode does not take
  std::uint64_t rejected_io = 0;         // a write to an unknown IO, an input, or of the wrong type
  std::uint64_t incomplete = 0;          // accepted while commanding, but without the mode's field
  std::uint64_t io_writes_applied = 0;
  std::uint64_t bad_cycles = 0;          // cycles without a timely valid reply
  std::uint64_t timeouts = 0;
  std::uint64_t quality_drops = 0;       // left COMMANDING_* because quality fell
  std::uint64_t safe_hold_entered = 0;
  std::uint64_t safety_stops = 0;        // safety_stop() calls that stopped the arm
};

enum class CommandResult : std::uint8_t {
  Accepted,
  Foreign,
  Malformed,
  Duplicate,
  RejectedSequence,
  RejectedPosition,
  RejectedMode,
  RejectedIo,
};
const char* to_string(CommandResult r) noexcept;

class RobotSession {
 public:
  RobotSession(const Peer& client, const RobotSessionConfig& config = {}) noexcept;

  void start() noexcept;                       // IDLE -> MONITORING_WAIT, empty quality window
  void stop() noexcept;                        // -> IDLE
  void request_commanding(bool on) noexcept;   // the robot program starts / ends the FRI motion
  // The robot's safety controller stopped the arm (a joint left its limits, a torque beyond its
  // limit): robot info's safety state becomes `level`, a commanding session ends at once (out of
  // COMMANDING_ACTIVE into the safe hold), and commanding does not start again until
  // clear_safety_stop() (KUKA: the stop acknowledged, the application started again).
  void safety_stop(SafetyState level) noexcept;
  void clear_safety_stop() noexcept;
  bool safety_stopped() const noexcept { return safety_stopped_; }
  void set_robot_info(const RobotInfo& info) noexcept { robot_info_ = info; }
  bool set_input(const IoValue& value) noexcept;  // a configured INPUT of the same type; false otherwise

  // The cycle boundary (see the header comment). `msg` carries the robot's measurements
  // (positions, torques, ipo position, timestamp, 2.7 external force); the session overwrites the
  // protocol fields (sequence, reflected sequence, state, quality, send period, receive
  // multiplier, command mode, robot info, IO values, 1.x commandedJointPosition).
  // The cycle advances even if encoding fails (e.g. a NaN measurement).
  EncodeStatus build_monitoring(MonitoringData& msg, std::int64_t now_ns, std::span<std::uint8_t> out,
                                std::size_t& len) noexcept;
  CommandResult on_command(std::span<const std::uint8_t> bytes, const Peer& from, std::int64_t now_ns) noexcept;

  Version version() const noexcept { return config_.version; }
  ClientCommandMode command_mode() const noexcept { return config_.command_mode; }
  SessionState state() const noexcept { return state_; }
  Quality quality() const noexcept { return quality_; }
  bool safe_hold() const noexcept { return safe_hold_; }
  // The torque to apply now (COMMANDING_ACTIVE, TORQUE mode), or nullptr (damped hold).
  const JointArray* torque_command() const noexcept {
    return active_with(ClientCommandMode::Torque) ? &applied_.joint_torque : nullptr;
  }
  // The joint position to servo to now (COMMANDING_ACTIVE, JOINT_POSITION mode), or nullptr.
  const JointArray* position_command() const noexcept {
    return active_with(ClientCommandMode::JointPosition) ? &applied_.joint_position : nullptr;
  }
  const RobotInfo& robot_info() const noexcept { return robot_info_; }
  const IoList& io() const noexcept { return io_; }                          // current IO values
  const CommandData& last_command() const noexcept { return last_cmd_; }  // last accepted
  // The command decoded by the last on_command call from the client, accepted or not (nullptr if it
  // did not come from the client or did not decode): what the client sent, for the caller's checks.
  const CommandData* last_decoded() const noexcept { return decoded_ ? &scratch_ : nullptr; }
  // COMMANDING_ACTIVE cycles without a complete command so far (the last value after leaving it).
  std::uint32_t silent_cycles() const noexcept { return silent_cycles_; }
  std::uint32_t sequence() const noexcept { return sequence_; }           // of the last message built
  const RobotCounters& counters() const noexcept { return counters_; }

 private:
  bool active_with(ClientCommandMode m) const noexcept {
    return state_ == SessionState::CommandingActive && has_applied_ && config_.command_mode == m;
  }
  void close_cycle() noexcept;
  void leave_commanding(bool timeout) noexcept;
  Quality quality_from_window() const noexcept;
  CommandResult check_commanding(const CommandData& c, bool& complete) const noexcept;
  void apply_io(const IoList& writes) noexcept;

  RobotSessionConfig config_;
  Peer client_;
  RobotCounters counters_;
  RobotInfo robot_info_{};
  IoList io_{};
  SessionState state_ = SessionState::Idle;
  Quality quality_ = Quality::Poor;
  bool commanding_requested_ = false;
  bool safe_hold_ = false;
  bool safety_stopped_ = false;
  bool decoded_ = false;             // scratch_ holds the last command decoded from the client

  // the open cycle
  std::uint32_t sequence_ = 0;
  bool sent_any_ = false;
  std::int64_t sent_ns_ = 0;
  bool cycle_reply_ok_ = false;      // timely valid reply reflecting sequence_
  bool cycle_complete_ = false;      // valid complete command this cycle
  JointArray reference_{};           // the position commands are checked against

  std::uint32_t wait_cycles_ = 0;    // COMMANDING_WAIT progress
  std::uint32_t silent_cycles_ = 0;  // COMMANDING_ACTIVE cycles without a complete command
  bool has_applied_ = false;
  CommandData applied_{};            // the complete command applied in COMMANDING_ACTIVE
  CommandData last_cmd_{};
  bool have_cmd_ = false;
  CommandData scratch_{};

  std::array<std::uint8_t, kMaxQualityWindow> window_{};  // 1 = bad cycle
  std::uint32_t window_pos_ = 0;
  std::uint32_t window_bad_ = 0;
};

}  // namespace fri
