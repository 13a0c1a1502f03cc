// An in-memory FRI exchange for tests: a RobotSession and a ClientSession of one version passing
// bytes to each other once per simulated 1 ms cycle, with knobs to drop or delay the client's
// replies. The client commands what the robot's session asks for (command_mode()), as an app must.
#pragma once

#include <array>
#include <vector>

#include "fixtures.hpp"
#include "fri/client_session.hpp"
#include "fri/robot_session.hpp"

namespace fri_test {

inline fri::Peer loop_peer(std::uint16_t port) {
  fri::Peer p;
  fri::Peer::parse("127.0.0.1", port, p);
  return p;
}

inline fri::RobotSessionConfig robot_config(fri::Version v, fri::ClientCommandMode mode = fri::ClientCommandMode::Torque) {
  fri::RobotSessionConfig rc;
  rc.version = v;
  rc.command_mode = mode;
  return rc;
}

inline fri::ClientConfig client_config(fri::Version v) {
  fri::ClientConfig cc;
  cc.version = v;
  return cc;
}

struct Loop {
  static constexpr std::int64_t kMs = 1'000'000;
  fri::Peer robot_peer = loop_peer(30200), client_peer = loop_peer(30201);
  fri::RobotSession robot;
  fri::ClientSession client;
  fri::MonitoringData meas;
  fri::JointArray tau{0.5, -0.5, 1.0, -1.0, 0.25, 0.0, 2.0};
  std::int64_t now = 0;
  std::array<std::uint8_t, fri::kMaxDatagramSize> buf{};

  explicit Loop(const fri::RobotSessionConfig& rc = {}) : Loop(rc, client_config(rc.version)) {}
  Loop(const fri::RobotSessionConfig& rc, const fri::ClientConfig& cc)
      : robot(loop_peer(30201), rc), client(cc), meas(sample_monitoring(41, rc.version)) {
    // The robot holds still: its interpolator is where it is.
    meas.ipo_joint_position = meas.measured_joint_position;
  }

  enum class Reply { Auto, None, NoCommand };
  // One robot cycle: monitoring message -> client -> (maybe) answer after `latency_ns`.
  fri::CommandResult cycle(Reply reply = Reply::Auto, std::int64_t latency_ns = 100'000) {
    now += kMs;
    std::size_t len = 0;
    if (robot.build_monitoring(meas, now, buf, len) != fri::EncodeStatus::Ok) return fri::CommandResult::Malformed;
    client.on_datagram(std::span(buf.data(), len), robot_peer, now);
    if (reply == Reply::None) return fri::CommandResult::Malformed;
    fri::BuildStatus b = fri::BuildStatus::NotCommanding;
    if (reply == Reply::Auto && client.may_command()) {
      if (client.command_mode() == fri::ClientCommandMode::Torque)
        b = client.build_command(client.latest().measured_joint_position, tau, buf, len);
      else if (client.command_mode() == fri::ClientCommandMode::JointPosition)
        b = client.build_position_command(client.latest().ipo_joint_position, buf, len);
    }
    if (b == fri::BuildStatus::NotCommanding) b = client.build_reply(buf, len);
    if (b != fri::BuildStatus::Ok) return fri::CommandResult::Malformed;
    return robot.on_command(std::span(buf.data(), len), client_peer, now + latency_ns);
  }

  // Cycles until the robot is in `s` (at most `max` cycles); returns the number used or -1.
  int run_until(fri::SessionState s, int max = 1000) {
    for (int i = 1; i <= max; ++i) {
      cycle();
      if (robot.state() == s) return i;
    }
    return -1;
  }
};

}  // namespace fri_test
