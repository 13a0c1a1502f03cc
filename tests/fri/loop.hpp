// An in-memory FRI exchange for tests: a RobotSession and a ClientSession passing bytes to each
// other once per simulated 1 ms cycle, with knobs to drop or delay the client's replies.
#pragma once

#include <array>
#include <vector>

#include "fixtures.hpp"
#include "fri/client_session.hpp"
#include "fri/robot_session.hpp"

namespace fri_test {

struct Loop {
  static constexpr std::int64_t kMs = 1'000'000;
  fri::Peer robot_peer, client_peer;
  fri::RobotSession robot;
  fri::ClientSession client;
  fri::MonitoringData meas = sample_monitoring();
  fri::JointArray tau{0.5, -0.5, 1.0, -1.0, 0.25, 0.0, 2.0};
  std::int64_t now = 0;
  std::array<std::uint8_t, fri::kMaxDatagramSize> buf{};

  explicit Loop(const fri::RobotConfig& rc = {}) : robot(make_client_peer(), rc) {
    fri::Peer::parse("127.0.0.1", 30200, robot_peer);
    fri::Peer::parse("127.0.0.1", 30201, client_peer);
  }
  static fri::Peer make_client_peer() {
    fri::Peer p;
    fri::Peer::parse("127.0.0.1", 30201, p);
    return p;
  }

  enum class Reply { Auto, None, NoTorque };
  // One robot cycle: monitoring message -> client -> (maybe) answer after `latency_ns`.
  fri::CommandResult cycle(Reply reply = Reply::Auto, std::int64_t latency_ns = 100'000) {
    now += kMs;
    std::size_t len = 0;
    if (robot.build_monitoring(meas, now, buf, len) != fri::EncodeStatus::Ok) return fri::CommandResult::Malformed;
    client.on_datagram(std::span(buf.data(), len), robot_peer, now);
    if (reply == Reply::None) return fri::CommandResult::Malformed;
    fri::BuildStatus b;
    if (reply == Reply::Auto && client.may_command())
      b = client.build_command(client.latest().measured_joint_position, tau, buf, len);
    else
      b = client.build_reply(buf, len);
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
