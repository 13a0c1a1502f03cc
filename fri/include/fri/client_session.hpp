// ClientSession: the controller's (FRI client's) side of the exchange, without sockets.
// Feed every received datagram in with its sender and CLOCK_MONOTONIC arrival time; answer the
// accepted monitoring message with build_command (torque) or build_reply (no torque).
//
// Rules:
//  * Peer lock: the sender of the first *valid* monitoring message becomes the robot; datagrams
//    from any other address are dropped unread and counted as `foreign` (reset() unlocks).
//  * Validation: decode_monitoring (fri/codec.hpp); a datagram that fails is dropped and counted
//    in `malformed` and `malformed_by_reason[DecodeStatus]` (NaN/Inf included). Never used.
//  * Sequence tracking on the robot's sequenceCounter, d = seq - last accepted seq (mod 2^32,
//    as a signed 32-bit difference):
//      d == 1  in order;  d > 1  accepted, d - 1 counted as `lost`;
//      d == 0  `duplicate`, dropped;  -resync_gap < d < 0  `out_of_order`, dropped (an old
//      message is never used; the `lost` count is not corrected);  d <= -resync_gap  the robot
//      restarted its counter: `resyncs`, accepted as the new baseline.
//  * Late: an accepted message arriving more than send_period x late_factor after the previous
//    accepted one is counted as `late` (it is still used).
//  * Connection loss: no accepted message for connection_timeout_ns -> lost (poll_timeout or the
//    next datagram notices it; counted once in `connection_losses`). While lost nothing may be
//    commanded; the first accepted message afterwards re-establishes the connection, and only a
//    COMMANDING_ACTIVE one allows commands again.
//  * Commanding: may_command() iff connected and the latest accepted message says
//    COMMANDING_ACTIVE. Each accepted message is answered at most once (AlreadyAnswered);
//    the answer carries our own sequence counter (+1 per answer) and reflects the answered
//    message's sequence. A torque command always carries a joint position as well.
// noexcept, no heap, no locks; not thread-safe (one RT thread owns it).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fri/codec.hpp"
#include "fri/messages.hpp"
#include "fri/peer.hpp"

namespace fri {

struct ClientConfig {
  double late_factor = 1.5;                          // late: gap > send period x this
  std::int64_t connection_timeout_ns = 50'000'000;   // no accepted message this long -> lost
  std::int32_t resync_gap = 1000;                    // backwards jump this large = counter restart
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
  std::uint64_t resyncs = 0;
  std::uint64_t connection_losses = 0;
  std::uint64_t replies_built = 0;   // answers without torque
  std::uint64_t commands_built = 0;  // torque commands
};

enum class RxStatus : std::uint8_t { Accepted, Foreign, Invalid, Duplicate, OutOfOrder };
const char* to_string(RxStatus s) noexcept;

enum class BuildStatus : std::uint8_t {
  Ok,
  NoMessage,        // nothing accepted yet, or the connection is lost
  AlreadyAnswered,  // the latest monitoring message was answered already
  NotCommanding,    // build_command outside COMMANDING_ACTIVE
  NonFinite,        // q or tau contains NaN/Inf
  BufferTooSmall,
};
const char* to_string(BuildStatus s) noexcept;

class ClientSession {
 public:
  explicit ClientSession(const ClientConfig& config = {}) noexcept : config_(config) {}

  RxStatus on_datagram(std::span<const std::uint8_t> bytes, const Peer& from, std::int64_t now_ns) noexcept;
  // True while an established connection is lost (no accepted message for the timeout).
  bool poll_timeout(std::int64_t now_ns) noexcept;

  // Torque command answering the latest accepted message (COMMANDING_ACTIVE only).
  BuildStatus build_command(const JointArray& q_cmd, const JointArray& tau_cmd, std::span<std::uint8_t> out,
                            std::size_t& len) noexcept;
  // Answer without torque (any state). In COMMANDING_WAIT / COMMANDING_ACTIVE it carries the
  // robot's interpolator position (measured position if absent) as joint position.
  BuildStatus build_reply(std::span<std::uint8_t> out, std::size_t& len) noexcept;

  bool may_command() const noexcept { return connected_ && latest_.session_state == SessionState::CommandingActive; }
  bool connected() const noexcept { return connected_; }
  bool locked() const noexcept { return locked_; }
  const Peer& robot() const noexcept { return robot_; }  // valid when locked()
  SessionState session_state() const noexcept { return latest_.session_state; }
  Quality quality() const noexcept { return latest_.quality; }
  const MonitoringData& latest() const noexcept { return latest_; }  // latest accepted message
  DecodeStatus last_decode_status() const noexcept { return last_decode_; }
  const ClientCounters& counters() const noexcept { return counters_; }

  // Forget the robot (unlock), the sequence baseline and the connection; counters are kept.
  void reset() noexcept;

 private:
  BuildStatus answer(const CommandData& cmd, std::span<std::uint8_t> out, std::size_t& len) noexcept;

  ClientConfig config_;
  ClientCounters counters_;
  MonitoringData latest_{};
  MonitoringData scratch_{};
  Peer robot_{};
  bool locked_ = false;
  bool connected_ = false;
  bool have_sequence_ = false;
  bool answered_ = true;
  std::int64_t last_arrival_ns_ = 0;
  std::uint32_t own_sequence_ = 0;
  DecodeStatus last_decode_ = DecodeStatus::Ok;
};

}  // namespace fri
