// RobotSession: the KUKA controller's side of the exchange (for iiwa-robot-sim), without sockets.
// Each robot cycle calls build_monitoring once (the cycle boundary) and sends the bytes to the
// client; every datagram received from the client goes to on_command.
//
// Cycle rule: build_monitoring first closes the previous cycle k (the one whose monitoring
// message had sequence k): the cycle is *good* iff a valid reply reflecting k arrived before
// this call and within late_reply_ns of k's send time. Good/bad enters a sliding window of
// quality_window cycles (unfilled slots count as bad: quality starts POOR and needs a full
// window of replies to reach EXCELLENT). Then the state machine and the timeout run, then the
// next message (sequence k+1, the new state and quality) is encoded.
//
// Quality from the bad fraction b of the window (documented thresholds, RobotConfig):
//   b <= 1 %  EXCELLENT,  b <= 5 %  GOOD,  b <= 15 %  FAIR,  otherwise POOR.
//
// State machine (evaluated at each cycle boundary):
//   IDLE             -- start() -->                  MONITORING_WAIT
//   MONITORING_WAIT  -- quality >= ready_quality --> MONITORING_READY
//   MONITORING_READY -- quality <  ready_quality --> MONITORING_WAIT
//                    -- commanding requested and quality >= ready_quality --> COMMANDING_WAIT
//   COMMANDING_WAIT  -- commanding_wait_cycles consecutive cycles with a valid reply carrying a
//                       joint position --> COMMANDING_ACTIVE (safe hold cleared)
//   COMMANDING_*     -- quality < min_commanding_quality --> MONITORING_WAIT (drop)
//   COMMANDING_ACTIVE-- timeout_cycles consecutive cycles without a valid torque command -->
//                       MONITORING_WAIT (timeout)
//   any              -- stop() --> IDLE
//   A drop or timeout out of COMMANDING_ACTIVE (or stop() while in it) enters safe hold: the robot
//   falls back to its damped hold, never to an old torque. Any drop out of COMMANDING_* clears the
//   commanding request: the robot program must request_commanding(true) again (auto_commanding
//   only makes start() request it).
//
// Command rule (on_command): from the client peer (else `foreign`), decodes (else `malformed`,
// per DecodeStatus), not a repeat of the last accepted client sequence (`duplicate`), reflects one
// of the last reflect_window monitoring sequences sent (else `rejected_sequence`), carries a joint
// position within position_tolerance of the last measured one in every joint (else
// `rejected_position`; in COMMANDING_* a joint position is required). Accepted commands count in
// `commands_received`; a torque command in COMMANDING_ACTIVE becomes the applied torque
// (torque_command()) until the next one, a timeout or a drop.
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

struct RobotConfig {
  std::uint32_t send_period_ms = 1;
  std::uint32_t quality_window = 100;           // cycles (1 .. kMaxQualityWindow)
  std::int64_t late_reply_ns = 800'000;         // reply later than this after its message = bad
  std::uint32_t excellent_max_bad_permille = 10;
  std::uint32_t good_max_bad_permille = 50;
  std::uint32_t fair_max_bad_permille = 150;
  Quality ready_quality = Quality::Good;        // needed for MONITORING_READY and COMMANDING_WAIT
  Quality min_commanding_quality = Quality::Fair;
  std::uint32_t commanding_wait_cycles = 10;
  std::uint32_t timeout_cycles = 5;             // cycles without torque command in ACTIVE -> safe hold
  std::uint32_t reflect_window = 4;             // accepted reflected sequences: the last n sent
  double position_tolerance = 0.05;             // rad per joint, |q_cmd - q_measured|
  bool auto_commanding = true;                  // start() also requests commanding
  ClientCommandMode command_mode = ClientCommandMode::Torque;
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
  std::uint64_t bad_cycles = 0;          // cycles without a timely valid reply
  std::uint64_t timeouts = 0;
  std::uint64_t quality_drops = 0;       // left COMMANDING_* because quality fell
  std::uint64_t safe_hold_entered = 0;
};

enum class CommandResult : std::uint8_t { Accepted, Foreign, Malformed, Duplicate, RejectedSequence, RejectedPosition };
const char* to_string(CommandResult r) noexcept;

class RobotSession {
 public:
  RobotSession(const Peer& client, const RobotConfig& config = {}) noexcept;

  void start() noexcept;                       // IDLE -> MONITORING_WAIT, empty quality window
  void stop() noexcept;                        // -> IDLE
  void request_commanding(bool on) noexcept;   // the robot program starts / ends the FRI motion

  // The cycle boundary (see the header comment). `msg` carries the robot's measurements
  // (positions, torques, ipo position, timestamp); the session overwrites the protocol fields
  // (sequence, reflected sequence, state, quality, send period, receive multiplier, command mode).
  // The cycle advances even if encoding fails (e.g. a NaN measurement).
  EncodeStatus build_monitoring(MonitoringData& msg, std::int64_t now_ns, std::span<std::uint8_t> out,
                                std::size_t& len) noexcept;
  CommandResult on_command(std::span<const std::uint8_t> bytes, const Peer& from, std::int64_t now_ns) noexcept;

  SessionState state() const noexcept { return state_; }
  Quality quality() const noexcept { return quality_; }
  bool safe_hold() const noexcept { return safe_hold_; }
  // The torque to apply now, or nullptr (robot holds position / damped hold).
  const JointArray* torque_command() const noexcept {
    return state_ == SessionState::CommandingActive && has_torque_ ? &torque_ : nullptr;
  }
  const CommandData& last_command() const noexcept { return last_cmd_; }  // last accepted
  std::uint32_t sequence() const noexcept { return sequence_; }           // of the last message built
  const RobotCounters& counters() const noexcept { return counters_; }

 private:
  void close_cycle() noexcept;
  void leave_commanding(bool timeout) noexcept;
  Quality quality_from_window() const noexcept;

  RobotConfig config_;
  Peer client_;
  RobotCounters counters_;
  SessionState state_ = SessionState::Idle;
  Quality quality_ = Quality::Poor;
  bool commanding_requested_ = false;
  bool safe_hold_ = false;

  // the open cycle
  std::uint32_t sequence_ = 0;
  bool sent_any_ = false;
  std::int64_t sent_ns_ = 0;
  bool cycle_reply_ok_ = false;      // timely valid reply reflecting sequence_
  bool cycle_position_ok_ = false;   // valid reply with joint position this cycle
  bool cycle_torque_ok_ = false;     // valid torque command this cycle
  JointArray measured_{};

  std::uint32_t wait_cycles_ = 0;    // COMMANDING_WAIT progress
  std::uint32_t silent_cycles_ = 0;  // COMMANDING_ACTIVE cycles without torque command
  bool has_torque_ = false;
  JointArray torque_{};
  CommandData last_cmd_{};
  bool have_cmd_ = false;
  CommandData scratch_{};

  std::array<std::uint8_t, kMaxQualityWindow> window_{};  // 1 = bad cycle
  std::uint32_t window_pos_ = 0;
  std::uint32_t window_bad_ = 0;
};

}  // namespace fri
