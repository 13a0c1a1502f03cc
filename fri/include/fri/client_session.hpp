// ClientSession: the controller's (FRI client's) side of the exchange, without sockets.
// Feed every received datagram in with its sender and CLOCK_MONOTONIC arrival time; answer the
// accepted monitoring message once, with what the robot's session asks for (command_mode()):
// build_command (TORQUE), build_position_command (JOINT_POSITION) or build_reply (no command).
//
// Rules:
//  * Version: ClientConfig::version selects the layout and framing (fri/version.hpp). With
//    detect_framing the first datagram that decodes decides between the 2.7 frame and the bare
//    message (1.x / 2.5: the configured one, or 2.5 if 2.7 was configured); detection() reports
//    what was found. A bare 1.15 and 2.5 message cannot be told apart reliably: that stays the
//    configured version.
//  * Peer lock: the sender of the first *valid* monitoring message becomes the robot; datagrams
//    from any other address are dropped unread and counted as `foreign` (reset() unlocks).
//  * Validation: decode_monitoring (fri/codec.hpp); a datagram that fails is dropped and counted
//    in `malformed` and `malformed_by_reason[DecodeStatus]` (framing, CRC, NaN/Inf included).
//  * Sequence tracking on the robot's sequenceCounter, d = seq - last accepted seq (mod 2^32,
//    as a signed 32-bit difference):
//      d == 1  in order;  d > 1  accepted, d - 1 counted as `lost`;
//      d == 0  `duplicate`, dropped;  d < 0  `out_of_order`, dropped (an old message is never
//      used; the `lost` count is not corrected), except for a robot restart (below).
//  * Robot restart (a new FRI session: KUKA's controller starts its counter again). Recognised
//      (a) after a connection loss: the first valid message from the robot is the new baseline
//          whatever its sequence; if its sequence is not ahead of the last one (d <= 0 and not a
//          repeat of the last message) the robot restarted: `resyncs`;
//      (b) without a silence: a message more than reorder_window behind the baseline is a restart
//          candidate (dropped, counted `out_of_order`); when the next message continues it (its
//          sequence 1 .. reorder_window ahead of the candidate) while still behind the baseline,
//          the restart is confirmed: `resyncs`, that message is the new baseline. A stale message
//          far behind is followed by the old stream instead, so it is never used.
//    A new session is never commanded on its first sight: commands resume only after it has been
//    seen outside COMMANDING_ACTIVE and then entering it (a KUKA session starts in IDLE /
//    MONITORING_WAIT; a counter that restarts while claiming COMMANDING_ACTIVE is not trusted).
//    resyncs() changing tells the caller to restart what depends on continuity (robot time base,
//    velocity estimate).
//  * Late: an accepted message arriving more than send_period x late_factor after the previous
//    accepted one is counted as `late` (it is still used).
//  * Connection loss: no accepted message for connection_timeout_ns -> lost (poll_timeout or the
//    next datagram notices it; counted once in `connection_losses`). While lost nothing may be
//    commanded; the first accepted message afterwards re-establishes the connection (rule (a)
//    above), and only a COMMANDING_ACTIVE one allows commands again.
//  * Answers (each accepted message at most once: AlreadyAnswered; our own sequence counter +1
//    per answer, reflecting the answered message's sequence), as KUKA's stock client answers:
//      build_reply        MONITORING_*: 1.x echoes commandedJointPosition as jointPosition
//                         (KUKA's 1.x LBRClient::monitor), 2.x sends the header only;
//                         COMMANDING_WAIT: jointPosition = the robot's ipo position (measured if
//                         absent), plus in TORQUE mode a zero jointTorque and in WRENCH mode a
//                         zero wrench: KUKA's consistency checks require the mode's command field
//                         in COMMANDING_WAIT already and ignore its value there; zero is the
//                         additional torque that does nothing, KUKA's own torque example sends
//                         its (reset) zero torques there;
//                         COMMANDING_ACTIVE: the ipo position only, i.e. a hold (JOINT_POSITION)
//                         or, in TORQUE mode, a command without torque that the robot times out
//                         into its safe hold; IDLE: header only.
//      build_command      COMMANDING_ACTIVE with client command mode TORQUE: joint position +
//                         torque (the robot checks the position in torque mode too).
//      build_position_command  COMMANDING_ACTIVE with JOINT_POSITION: joint position only.
//    A command in the wrong mode is refused (WrongCommandMode): command_mode() says what the
//    robot's FRI session expects; WRENCH and CARTESIAN_POSE commanding are not offered.
//  * IO outputs: set_output stages a value for the next answer (writeIORequest), checked against
//    the latest message's IO list (exists, OUTPUT, same type, consistent value).
// noexcept, no heap, no locks; not thread-safe (one RT thread owns it).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fri/codec.hpp"
#include "fri/framing.hpp"
#include "fri/messages.hpp"
#include "fri/peer.hpp"

namespace fri {

struct ClientConfig {
  Version version = Version::V1_15;                  // layout and framing expected from the robot
  bool detect_framing = false;                       // let the first decodable datagram decide the framing
  double late_factor = 1.5;                          // late: gap > send period x this
  std::int64_t connection_timeout_ns = 50'000'000;   // no accepted message this long -> lost
  std::int32_t reorder_window = 100;                 // further behind: a restart candidate (rule (b))
};

struct ClientCounters {
  std::uint64_t received = 0;   // every datagram fed to on_datagram
  std::uint64_t accepted = 0;   // valid, new, used
  std::uint64_t foreign = 0;    // from another address than the locked robot
  std::uint64_t malformed = 0;  // decode failed, any reason (sum of malformed_by_reason)
  std::array<std::uint64_t, kNumDecodeStatus> malformed_by_reason{};  // index: DecodeStatus
  std::uint64_t lost = 0;       // sequence numbers skipped
  std::uint64_t duplicate = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t late = 0;
  std::uint64_t resyncs = 0;    // robot restarts recognised (new sessions)
  std::uint64_t connection_losses = 0;
  std::uint64_t replies_built = 0;            // answers without a command (build_reply)
  std::uint64_t commands_built = 0;           // torque commands
  std::uint64_t position_commands_built = 0;  // joint position commands
};

// What framing detection found (ClientConfig::detect_framing).
struct FramingDetection {
  bool done = false;                  // a datagram decided it (only the first valid one does)
  Framing found = Framing::Unknown;
  Version configured = Version::V1_15;
  Version version = Version::V1_15;   // in use from then on
};

enum class DatagramStatus : std::uint8_t { Accepted, Foreign, Invalid, Duplicate, OutOfOrder };
const char* to_string(DatagramStatus s) noexcept;

enum class BuildStatus : std::uint8_t {
  Ok,
  NoMessage,         // nothing accepted yet, or the connection is lost
  AlreadyAnswered,   // the latest monitoring message was answered already
  NotCommanding,     // a command outside COMMANDING_ACTIVE
  WrongCommandMode,  // the robot's client command mode asks for another kind of command
  NonFinite,         // q or tau contains NaN/Inf
  BufferTooSmall,
};
const char* to_string(BuildStatus s) noexcept;

enum class IoStatus : std::uint8_t { Ok, NoMessage, UnknownName, NotAnOutput, WrongType, InvalidValue, Full };
const char* to_string(IoStatus s) noexcept;

class ClientSession {
 public:
  explicit ClientSession(const ClientConfig& config = {}) noexcept
      : config_(config), version_(config.version) {
    detection_.configured = detection_.version = config.version;
  }

  DatagramStatus on_datagram(std::span<const std::uint8_t> bytes, const Peer& from, std::int64_t now_ns) noexcept;
  // True while an established connection is lost (no accepted message for the timeout).
  bool poll_timeout(std::int64_t now_ns) noexcept;

  // Torque command answering the latest accepted message (COMMANDING_ACTIVE, mode TORQUE).
  BuildStatus build_command(const JointArray& q_cmd, const JointArray& tau_cmd, std::span<std::uint8_t> out,
                            std::size_t& len) noexcept;
  // Joint position command (COMMANDING_ACTIVE, mode JOINT_POSITION).
  BuildStatus build_position_command(const JointArray& q_cmd, std::span<std::uint8_t> out, std::size_t& len) noexcept;
  // The stock client's answer for the state and mode (see the header comment), any state.
  BuildStatus build_reply(std::span<std::uint8_t> out, std::size_t& len) noexcept;
  // Stage an IO output for the next answer (replaces a staged value of the same name).
  IoStatus set_output(const IoValue& value) noexcept;

  bool may_command() const noexcept {
    return connected_ && !await_activation_ && latest_.session_state == SessionState::CommandingActive;
  }
  // A new session (robot restart) was recognised and has not yet been seen entering COMMANDING_ACTIVE.
  bool awaiting_activation() const noexcept { return await_activation_; }
  // What the robot's FRI session expects to be commanded (ipoData.clientCommandMode).
  ClientCommandMode command_mode() const noexcept { return latest_.client_command_mode; }
  bool connected() const noexcept { return connected_; }
  bool locked() const noexcept { return locked_; }
  const Peer& robot() const noexcept { return robot_; }  // valid when locked()
  Version version() const noexcept { return version_; }
  const FramingDetection& detection() const noexcept { return detection_; }
  SessionState session_state() const noexcept { return latest_.session_state; }
  Quality quality() const noexcept { return latest_.quality; }
  const MonitoringData& latest() const noexcept { return latest_; }  // latest accepted message
  DecodeStatus last_decode_status() const noexcept { return last_decode_; }
  const ClientCounters& counters() const noexcept { return counters_; }

  // Forget the robot (unlock), the sequence baseline, the connection and a framing detection;
  // counters are kept.
  void reset() noexcept;

 private:
  DecodeStatus decode(std::span<const std::uint8_t> bytes) noexcept;
  DatagramStatus check_sequence(std::int64_t now_ns, bool was_lost) noexcept;
  BuildStatus check_command(ClientCommandMode mode, std::size_t& len) const noexcept;
  BuildStatus answer(CommandData& cmd, std::span<std::uint8_t> out, std::size_t& len) noexcept;
  const JointArray& hold_position() const noexcept;

  ClientConfig config_;
  Version version_;
  FramingDetection detection_{};
  ClientCounters counters_;
  MonitoringData latest_{};
  MonitoringData scratch_{};
  IoList pending_io_{};
  Peer robot_{};
  bool locked_ = false;
  bool connected_ = false;
  bool have_sequence_ = false;
  bool answered_ = true;
  bool await_activation_ = false;    // a new session: no command before it is seen entering ACTIVE
  bool have_candidate_ = false;      // a restart candidate (rule (b)) ...
  std::uint32_t candidate_seq_ = 0;  // ... and its sequence
  std::int64_t last_arrival_ns_ = 0;
  std::uint32_t own_sequence_ = 0;
  DecodeStatus last_decode_ = DecodeStatus::Ok;
};

}  // namespace fri
