#include "loop/fri_transport.hpp"

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <rt/clock.hpp>

namespace loop {

FriTransport::FriTransport(const FriTransportConfig& c)
    : cfg_(c), session_([&] {
        fri::ClientConfig cc;
        cc.connection_timeout_ns = c.connection_timeout_ns;
        cc.version = c.version;
        cc.detect_framing = c.detect_framing;
        return cc;
      }()),
      lock_(c.phase), velocity_(c.velocity_cutoff_hz) {}

std::string FriTransport::describe_start() const {
  return "the robot's monitoring messages on UDP port " + std::to_string(cfg_.port);
}

std::string FriTransport::describe() const {
  const fri::FramingDetection& det = session_.detection();
  std::string s = "robot at " + std::string(session_.robot().to_string().data()) + ", session " + state_name() +
                  ", FRI " + fri::to_string(session_.version());
  if (det.done) s += std::string(" (framing detected: ") + fri::to_string(det.found) + ")";
  return s;
}

bool FriTransport::start(double timeout_s, Measurement& first, std::string& error) {
  if (!socket_.open(cfg_.bind_host.c_str(), cfg_.port)) {
    error = "cannot bind UDP " + cfg_.bind_host + ":" + std::to_string(cfg_.port) + ": " +
            std::strerror(socket_.last_error());
    return false;
  }
  const std::int64_t start = rt::monotonic_ns();
  const std::int64_t limit = timeout_s < 0 ? INT64_MAX : start + static_cast<std::int64_t>(timeout_s * 1e9);
  while (rt::monotonic_ns() < limit) {
    const fri::SocketStatus s = socket_.wait_readable(std::chrono::milliseconds(100));
    if (s == fri::SocketStatus::Error) {
      error = std::string("waiting for the robot: ") + std::strerror(socket_.last_error());
      return false;
    }
    if (s == fri::SocketStatus::Ok && drain(rt::monotonic_ns())) {
      fill(first);
      first.x.v.setZero();  // one sample: no velocity estimate yet (the robot is at rest when FRI starts)
      return true;
    }
  }
  error = "no valid monitoring message from a robot within " + std::to_string(timeout_s) + " s on port " +
          std::to_string(cfg_.port);
  const fri::ClientCounters& c = session_.counters();
  if (c.malformed > 0) {
    error += ": " + std::to_string(c.malformed) + " datagram(s) did not decode as FRI " + fri::to_string(cfg_.version) + " (";
    for (std::size_t r = 1, n = 0; r < fri::kNumDecodeStatus; ++r)
      if (c.malformed_by_reason[r] > 0)
        error += std::string(n++ ? ", " : "") + fri::to_string(static_cast<fri::DecodeStatus>(r)) + " " +
                 std::to_string(c.malformed_by_reason[r]);
    error += "); is --fri-version the robot's?";
  }
  return false;
}

bool FriTransport::drain(std::int64_t now_ns) noexcept {
  bool fresh = false;
  socket_.drain(rx_buf_, truncated_, [&](std::span<const std::uint8_t> bytes, const fri::Peer& from) {
    if (session_.on_datagram(bytes, from, now_ns) == fri::DatagramStatus::Accepted) {
      fresh = true;
      arrival_ns_ = now_ns;
    }
  });
  return fresh;
}

std::int64_t FriTransport::robot_time_ns(const fri::MonitoringData& d) noexcept {
  const std::int64_t stamp = d.has_timestamp ? static_cast<std::int64_t>(d.timestamp_sec) * 1'000'000'000 +
                                                   static_cast<std::int64_t>(d.timestamp_nanosec)
                                             : arrival_ns_;
  const bool restarted = session_.counters().resyncs != resyncs_seen_;
  resyncs_seen_ = session_.counters().resyncs;
  if (!have_time0_) {
    time0_ns_ = stamp;
    have_time0_ = true;
  } else if (restarted || stamp <= last_stamp_ns_ ||
             stamp - last_stamp_ns_ > (arrival_ns_ - last_arrival_ns_) + cfg_.max_time_jump_ns) {
    const std::int64_t period_ns = 1'000'000LL * (d.send_period_ms > 0 ? d.send_period_ms : 1);
    time0_ns_ = stamp - (last_t_ns_ + period_ns);
    ++time_rebases_;
  }
  if (restarted) velocity_.reset();  // a new session: the arm is wherever the restarted robot has it
  last_stamp_ns_ = stamp;
  last_arrival_ns_ = arrival_ns_;
  return last_t_ns_ = stamp - time0_ns_;
}

void FriTransport::track_safety_state(const fri::MonitoringData& d) noexcept {
  safety_state_ = d.robot_info.has_safety_state ? d.robot_info.safety_state : fri::SafetyState::NormalOperation;
  const bool stopped = safety_state_ != fri::SafetyState::NormalOperation;
  if (stopped && !in_safety_stop_) ++safety_stops_;
  in_safety_stop_ = stopped;
}

void FriTransport::fill(Measurement& m) noexcept {
  const fri::MonitoringData& d = session_.latest();
  m.t_ns = robot_time_ns(d);
  m.t = 1e-9 * static_cast<double>(m.t_ns);
  track_safety_state(d);
  for (int j = 0; j < solver::kNq; ++j) {
    m.x.q(j) = d.measured_joint_position[static_cast<std::size_t>(j)];
    m.tau_measured(j) = d.measured_torque[static_cast<std::size_t>(j)];
  }
  m.x.v = velocity_.update(m.t, m.x.q);
}

RxStatus FriTransport::receive(std::int64_t deadline_ns, Measurement& m) noexcept {
  if (!lock_.wait(deadline_ns, [this](std::int64_t now) { return drain(now); })) {
    ++no_message_;
    return session_.poll_timeout(rt::monotonic_ns()) || !session_.connected() ? RxStatus::Lost : RxStatus::None;
  }
  fill(m);
  return RxStatus::Fresh;
}

bool FriTransport::send(const VectorQ& tau_wire) noexcept {
  std::size_t len = 0;
  fri::BuildStatus b;
  bool torque = false;
  if (session_.may_command() && session_.command_mode() != fri::ClientCommandMode::Torque) {
    ++mode_refused_;  // not a torque session: answer without command (the robot holds)
    refused_mode_ = session_.command_mode();
  }
  if (tau_wire.allFinite() && may_command()) {
    fri::JointArray q{}, tau{};
    const fri::MonitoringData& d = session_.latest();
    for (std::size_t j = 0; j < q.size(); ++j) {
      q[j] = d.measured_joint_position[j];
      tau[j] = tau_wire(static_cast<int>(j));
    }
    b = session_.build_command(q, tau, tx_buf_, len);
    torque = b == fri::BuildStatus::Ok;
  } else {
    b = session_.build_reply(tx_buf_, len);
  }
  if (b != fri::BuildStatus::Ok) return false;
  if (socket_.send_to(std::span<const std::uint8_t>(tx_buf_.data(), len), session_.robot()) != fri::SocketStatus::Ok) {
    ++send_errors_;
    return false;
  }
  ++sent_;
  return torque;
}

TransportCounters FriTransport::counters() const noexcept {
  const fri::ClientCounters& c = session_.counters();
  TransportCounters t;
  t.received = c.received;
  t.accepted = c.accepted;
  t.sent = sent_;
  t.commands = c.commands_built;
  t.lost = c.lost;
  t.late = c.late;
  t.malformed = c.malformed + truncated_;
  t.send_errors = send_errors_;
  t.cycles_without_measurement = no_message_;
  t.safety_stops = safety_stops_;
  return t;
}

void FriTransport::report(nlohmann::json& j) const {
  const fri::ClientCounters& c = session_.counters();
  j["messages"] = {{"sent", sent_},
                   {"received", c.received},
                   {"accepted", c.accepted},
                   {"lost", c.lost},
                   {"late", c.late},
                   {"malformed", c.malformed + truncated_},
                   {"out_of_order", c.out_of_order},
                   {"duplicate", c.duplicate},
                   {"foreign", c.foreign},
                   {"resyncs", c.resyncs},
                   {"send_errors", send_errors_},
                   {"cycles_without_message", no_message_},
                   {"commands", c.commands_built},
                   {"replies_without_torque", c.replies_built}};
  const fri::FramingDetection& det = session_.detection();
  j["session"] = {{"robot", std::string(session_.robot().to_string().data())},
                  {"fri_version", fri::to_string(session_.version())},
                  {"framing_detected", det.done ? nlohmann::json(fri::to_string(det.found)) : nlohmann::json(nullptr)},
                  {"final_state", fri::to_string(session_.session_state())},
                  {"client_command_mode", fri::to_string(session_.command_mode())},
                  {"connection_losses", c.connection_losses},
                  {"resyncs", c.resyncs},
                  {"time_rebases", time_rebases_},
                  {"robot_safety_stops", safety_stops_},
                  {"robot_safety_state", fri::to_string(safety_state_)}};
  j["messages"]["malformed_by_reason"] = nlohmann::json::object();
  for (std::size_t r = 1; r < fri::kNumDecodeStatus; ++r)
    if (c.malformed_by_reason[r] > 0)
      j["messages"]["malformed_by_reason"][fri::to_string(static_cast<fri::DecodeStatus>(r))] = c.malformed_by_reason[r];
  if (mode_refused_ > 0)
    j["session"]["command_mode_refused"] = {
        {"cycles", mode_refused_},
        {"reason", std::string("the robot's FRI session asks for client command mode ") + fri::to_string(refused_mode_) +
                       "; iiwa-mpc commands joint torques only: configure the FRI session with client command mode TORQUE"}};
}

}  // namespace loop
