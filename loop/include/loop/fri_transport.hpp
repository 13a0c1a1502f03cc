// The FRI client as a loop::Transport: a UDP socket bound to the client port, the protocol session
// (fri::ClientSession: peer lock, sequence tracking, session state), the phase lock of the loop's
// deadlines to the robot's send times (rt::PhaseLock) and the joint-velocity estimate from the
// measured positions (FRI sends positions only; control::VelocityEstimator).
//
// The robot is the clock of an FRI connection: it sends a monitoring message every send period and
// expects the answer before the next one. receive() waits up to the phase lock's window after the
// cycle's deadline for that message; send() answers it: a torque command (with the measured joint
// position, which the robot checks in torque mode) when the robot is in COMMANDING_ACTIVE with client
// command mode TORQUE, otherwise the reply KUKA's stock client sends (fri::ClientSession::build_reply:
// the 1.x echo, the ipo position and a zero torque in COMMANDING_WAIT). The KUKA controller adds
// gravity itself (robot_adds_gravity() is true). Versions 1.15, 2.5, 2.7 (fri/version.hpp).
//
// Client command mode: iiwa-mpc is a torque controller. When the robot's FRI session asks for another
// mode (JOINT_POSITION, WRENCH, CARTESIAN_POSE) it refuses to command: may_command() stays false, every
// answer is the reply without command (in COMMANDING_ACTIVE: the robot's own ipo position, the arm
// holds), the refused cycles are counted and the report names the mode and what to configure.
// Robot time is kept in integer ns (the message's sec + nanosec) from the first message. It stays
// continuous for the loop: a robot restart (fri::ClientSession's resyncs: a new session, whose clock
// starts again), a time stamp that goes back, or one that jumps ahead of the local arrival clock by
// more than max_time_jump_ns (a corrupted time stamp that still decodes) continues the loop's time one
// send period after the last (counted as `time_rebases`); a restart also restarts the velocity
// estimate (the arm's position jumps). A robot safety stop (robot info safety state other than
// NORMAL_OPERATION) is counted (TransportCounters::safety_stops) and reported with the state.
// Everything after start() is noexcept and allocation-free.
#pragma once

#include <array>
#include <control/velocity_estimator.hpp>
#include <cstdint>
#include <fri/client_session.hpp>
#include <fri/udp.hpp>
#include <loop/transport.hpp>
#include <rt/phase_lock.hpp>
#include <string>

namespace loop {

struct FriTransportConfig {
  std::string bind_host = "0.0.0.0";
  std::uint16_t port = 30200;
  fri::Version version = fri::Version::V1_15;
  bool detect_framing = false;  // let the first datagram decide bare (1.x / 2.5) or framed (2.7)
  double velocity_cutoff_hz = 200.0;
  rt::PhaseLockConfig phase;  // rx_window: how long a cycle waits for the robot's message
  std::int64_t connection_timeout_ns = 50'000'000;
  std::int64_t max_time_jump_ns = 100'000'000;  // robot time ahead of the arrival clock by more: a rebase
};

class FriTransport final : public Transport {
 public:
  explicit FriTransport(const FriTransportConfig& c);

  const char* name() const noexcept override { return "fri"; }
  std::string describe_start() const override;
  // Binds the socket, waits for the first valid monitoring message.
  bool start(double timeout_s, Measurement& first, std::string& error) override;
  // The robot's address, the session state, the FRI version and what framing detection found.
  std::string describe() const override;
  RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept override;
  bool send(const VectorQ& tau_wire) noexcept override;
  bool robot_adds_gravity() const noexcept override { return true; }
  bool paced_by_robot() const noexcept override { return true; }
  bool may_command() const noexcept override {
    return session_.may_command() && session_.command_mode() == fri::ClientCommandMode::Torque;
  }
  std::uint8_t state_code() const noexcept override { return static_cast<std::uint8_t>(session_.session_state()); }
  const char* state_name() const noexcept override { return fri::to_string(session_.session_state()); }
  std::int64_t phase_correction_ns() const noexcept override { return lock_.correction_ns(); }
  TransportCounters counters() const noexcept override;
  void report(nlohmann::json& report) const override;

  const fri::ClientSession& session() const noexcept { return session_; }

 private:
  bool drain(std::int64_t now_ns) noexcept;  // true if a new message was accepted
  void fill(Measurement& m) noexcept;
  std::int64_t robot_time_ns(const fri::MonitoringData& d) noexcept;  // the loop's time base (above)
  void track_safety_state(const fri::MonitoringData& d) noexcept;

  FriTransportConfig cfg_;
  fri::UdpSocket socket_;
  fri::ClientSession session_;
  rt::PhaseLock<> lock_;
  control::VelocityEstimator velocity_;
  std::array<std::uint8_t, fri::kMaxDatagramSize + 64> rx_buf_{};
  std::array<std::uint8_t, fri::kMaxCommandMessageSize> tx_buf_{};
  bool have_time0_ = false;
  std::int64_t time0_ns_ = 0;
  std::int64_t last_stamp_ns_ = 0, last_t_ns_ = 0, last_arrival_ns_ = 0, arrival_ns_ = 0;
  std::uint64_t resyncs_seen_ = 0, time_rebases_ = 0;
  std::uint64_t safety_stops_ = 0;
  bool in_safety_stop_ = false;
  fri::SafetyState safety_state_ = fri::SafetyState::NormalOperation;
  std::uint64_t sent_ = 0, send_errors_ = 0, truncated_ = 0, no_message_ = 0;
  std::uint64_t mode_refused_ = 0;  // COMMANDING_ACTIVE cycles in a mode we do not command
  fri::ClientCommandMode refused_mode_ = fri::ClientCommandMode::Torque;
};

}  // namespace loop
