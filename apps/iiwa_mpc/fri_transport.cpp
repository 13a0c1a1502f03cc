#include "fri_transport.hpp"

#include <cerrno>
#include <cstring>
#include <rt/clock.hpp>

namespace iiwa_mpc {

FriTransport::FriTransport(const FriTransportConfig& c)
    : cfg_(c), session_([&] {
        fri::ClientConfig cc;
        cc.connection_timeout_ns = c.connection_timeout_ns;
        return cc;
      }()),
      velocity_(c.velocity_cutoff_hz) {}

bool FriTransport::open(std::string& error) {
  if (!socket_.open(cfg_.bind_host.c_str(), cfg_.port)) {
    error = "cannot bind UDP " + cfg_.bind_host + ":" + std::to_string(cfg_.port) + ": " +
            std::strerror(socket_.last_error());
    return false;
  }
  return true;
}

bool FriTransport::wait_for_robot(double timeout_s, std::string& error) {
  const std::int64_t start = rt::monotonic_ns();
  const std::int64_t limit = timeout_s < 0 ? INT64_MAX : start + static_cast<std::int64_t>(timeout_s * 1e9);
  while (rt::monotonic_ns() < limit) {
    const fri::SocketStatus s = socket_.wait_readable(std::chrono::milliseconds(100));
    if (s == fri::SocketStatus::Error) {
      error = std::string("waiting for the robot: ") + std::strerror(socket_.last_error());
      return false;
    }
    if (s == fri::SocketStatus::Ok && drain(rt::monotonic_ns())) return true;
  }
  error = "no valid monitoring message from a robot within " + std::to_string(timeout_s) + " s on port " +
          std::to_string(cfg_.port);
  return false;
}

bool FriTransport::drain(std::int64_t now_ns) noexcept {
  bool fresh = false;
  for (int guard = 0; guard < 64; ++guard) {
    std::size_t len = 0;
    fri::Peer from;
    const fri::SocketStatus s = socket_.recv_from(rx_buf_, len, from);
    if (s == fri::SocketStatus::WouldBlock || s == fri::SocketStatus::Error) break;
    if (s == fri::SocketStatus::Truncated) {  // larger than any valid message: dropped, counted
      ++truncated_;
      continue;
    }
    if (session_.on_datagram(std::span<const std::uint8_t>(rx_buf_.data(), len), from, now_ns) ==
        fri::RxStatus::Accepted)
      fresh = true;
  }
  return fresh;
}

FriTransport::Rx FriTransport::receive(std::int64_t deadline_ns, RxSample& sample) noexcept {
  phase_correction_ns_ = 0;
  std::int64_t now = rt::monotonic_ns();
  bool fresh = drain(now);
  if (fresh) {
    phase_correction_ns_ = -cfg_.creep_ns;  // it was waiting: wake a little earlier next time
  } else {
    const std::int64_t end = deadline_ns + cfg_.rx_window_ns;
    while (!fresh && now < end) {
      rt::sleep_until_monotonic_ns(std::min(now + cfg_.poll_step_ns, end));
      now = rt::monotonic_ns();
      fresh = drain(now);
    }
    // Caught arriving: move the next deadline toward (this arrival + one period + guard), by at most
    // max_jump per cycle, so that one late robot send does not push every later answer late.
    if (fresh) {
      const std::int64_t want = (now - deadline_ns) + cfg_.guard_ns - cfg_.poll_step_ns / 2;
      phase_correction_ns_ = want < cfg_.max_jump_ns ? want : cfg_.max_jump_ns;
    }
  }
  if (!fresh) {
    ++no_message_;
    return session_.poll_timeout(rt::monotonic_ns()) || !session_.connected() ? Rx::Lost : Rx::None;
  }
  const fri::MonitoringData& m = session_.latest();
  const double t_robot = m.has_timestamp ? m.timestamp_sec + 1e-9 * m.timestamp_nanosec : 1e-9 * static_cast<double>(now);
  if (!have_time0_) {
    time0_ = t_robot;
    have_time0_ = true;
  }
  sample.t = t_robot - time0_;
  for (int j = 0; j < 7; ++j) {
    sample.x.q(j) = m.measured_joint_position[static_cast<std::size_t>(j)];
    sample.tau_measured(j) = m.measured_torque[static_cast<std::size_t>(j)];
  }
  sample.x.v = velocity_.update(sample.t, sample.x.q);
  return Rx::Fresh;
}

bool FriTransport::answer(const iiwa14::VectorQ& tau_cmd, bool torque_valid, bool& commanded) noexcept {
  commanded = false;
  std::size_t len = 0;
  fri::BuildStatus b;
  if (torque_valid && session_.may_command()) {
    fri::JointArray q{}, tau{};
    const fri::MonitoringData& m = session_.latest();
    for (std::size_t j = 0; j < 7; ++j) {
      q[j] = m.measured_joint_position[j];
      tau[j] = tau_cmd(static_cast<int>(j));
    }
    b = session_.build_command(q, tau, tx_buf_, len);
    commanded = b == fri::BuildStatus::Ok;
  } else {
    b = session_.build_reply(tx_buf_, len);
  }
  if (b != fri::BuildStatus::Ok) return false;
  const fri::SocketStatus s = socket_.send_to(std::span<const std::uint8_t>(tx_buf_.data(), len), session_.robot());
  if (s != fri::SocketStatus::Ok) {
    ++send_errors_;
    commanded = false;
    return false;
  }
  ++sent_;
  return true;
}

}  // namespace iiwa_mpc
