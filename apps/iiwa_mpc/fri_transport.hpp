// The FRI client side of iiwa-mpc: a UDP socket bound to --port, the protocol session
// (fri::ClientSession: peer lock, sequence tracking, session state), and the joint-velocity estimate
// from the measured positions (FRI sends positions only).
//
// Timing. The robot is the clock of an FRI connection: it sends a monitoring message every send
// period and expects the answer before the next one. Our loop wakes on its own absolute
// CLOCK_MONOTONIC deadlines, so the transport phase-locks those deadlines to the robot:
//   - at a wake-up the socket is drained without blocking; if no new message is there yet, it polls
//     again every poll_step (clock_nanosleep, absolute) for at most rx_window;
//   - a message found while polling arrived within poll_step: the next deadline is moved toward
//     arrival + guard (one period later), i.e. just after the robot's next send, by at most max_jump
//     per cycle (a single late send must not shift every later answer);
//   - a message already waiting at the wake-up arrived earlier by an unknown amount: the phase
//     creeps earlier by `creep` per cycle until a message is caught arriving again.
// phase_correction_ns() returns the shift to apply to the timer (0: none).
// Everything after open()/wait_for_robot() is noexcept and allocation-free.
#pragma once

#include <control/velocity_estimator.hpp>
#include <cstdint>
#include <fri/client_session.hpp>
#include <fri/udp.hpp>
#include <string>

namespace iiwa_mpc {

struct FriTransportConfig {
  std::string bind_host = "0.0.0.0";
  std::uint16_t port = 30200;
  double velocity_cutoff_hz = 200.0;
  std::int64_t rx_window_ns = 500'000;  // how long a cycle waits for the robot's message
  std::int64_t poll_step_ns = 20'000;
  std::int64_t guard_ns = 30'000;       // wake this long after the expected arrival
  std::int64_t creep_ns = 10'000;
  std::int64_t max_jump_ns = 100'000;   // largest forward phase correction per cycle
  std::int64_t connection_timeout_ns = 50'000'000;
};

struct RxSample {
  double t = 0.0;            // robot time of the message (s since the first message)
  control::JointState x;     // measured q, estimated v
  iiwa14::VectorQ tau_measured;
};

class FriTransport {
 public:
  explicit FriTransport(const FriTransportConfig& c);

  // Not real-time: bind the socket; wait (up to timeout_s, < 0 = forever) for the first valid
  // monitoring message. false + error on failure.
  bool open(std::string& error);
  bool wait_for_robot(double timeout_s, std::string& error);

  enum class Rx { Fresh, None, Lost };
  // Drains the socket (and polls up to the rx window after `deadline_ns`); Fresh when a new monitoring
  // message was accepted (sample filled), Lost when the session timed out.
  Rx receive(std::int64_t deadline_ns, RxSample& sample) noexcept;
  // Answers the latest message: the torque command (with the measured joint position, which the robot
  // checks in torque mode) when the robot is in COMMANDING_ACTIVE, else a reply without torque.
  // Returns true when a datagram was sent; `commanded` tells whether it carried a torque.
  bool answer(const iiwa14::VectorQ& tau_cmd, bool torque_valid, bool& commanded) noexcept;

  std::int64_t phase_correction_ns() const noexcept { return phase_correction_ns_; }
  bool may_command() const noexcept { return session_.may_command(); }
  const fri::ClientSession& session() const noexcept { return session_; }
  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t send_errors() const noexcept { return send_errors_; }
  std::uint64_t truncated() const noexcept { return truncated_; }
  std::uint64_t cycles_without_message() const noexcept { return no_message_; }

 private:
  bool drain(std::int64_t now_ns) noexcept;  // true if a new message was accepted

  FriTransportConfig cfg_;
  fri::UdpSocket socket_;
  fri::ClientSession session_;
  control::VelocityEstimator velocity_;
  std::array<std::uint8_t, fri::kMaxDatagramSize + 64> rx_buf_{};
  std::array<std::uint8_t, fri::kMaxCommandMessageSize> tx_buf_{};
  bool have_time0_ = false;
  double time0_ = 0.0;
  std::int64_t phase_correction_ns_ = 0;
  std::uint64_t sent_ = 0, send_errors_ = 0, truncated_ = 0, no_message_ = 0;
};

}  // namespace iiwa_mpc
