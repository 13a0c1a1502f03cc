// Every FRI decoder (monitoring and command message, versions 1.15 / 2.5 / 2.7) on any datagram: an
// Ok decode never carries a non-finite value, an out-of-range enum or an inconsistent IO value; the
// client session fed the same bytes as the robot's datagrams never lets the controller command from
// a message that is not a valid COMMANDING_ACTIVE one, and what it builds decodes again.
#include <array>
#include <cmath>
#include <fri/client_session.hpp>
#include <fri/codec.hpp>

#include "fuzz_target.hpp"

namespace {

using namespace fri;

template <std::size_t N>
bool finite(const std::array<double, N>& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

bool io_ok(const IoList& l) {
  if (l.count > kMaxIoValues) return false;
  for (std::size_t i = 0; i < l.count; ++i)
    if (!io_value_consistent(l.values[i]) || (l.values[i].has_analog && !std::isfinite(l.values[i].analog))) return false;
  return true;
}

void check_monitoring(Version v, std::span<const std::uint8_t> b) {
  MonitoringData m;
  if (decode_monitoring(v, b, m) != DecodeStatus::Ok) return;
  FUZZ_CHECK(finite(m.measured_joint_position) && finite(m.measured_torque) && finite(m.commanded_torque));
  FUZZ_CHECK(finite(m.external_torque) && finite(m.ipo_joint_position) && finite(m.commanded_joint_position));
  FUZZ_CHECK(finite(m.external_force) && std::isfinite(m.tracking_performance));
  FUZZ_CHECK(static_cast<int>(m.session_state) <= kMaxSessionState);
  FUZZ_CHECK(static_cast<int>(m.quality) <= kMaxQuality);
  FUZZ_CHECK(static_cast<int>(m.client_command_mode) <= max_client_command_mode(v));
  FUZZ_CHECK(m.robot_info.drive_state_count == 0 || m.robot_info.drive_state_count == kNumJoints);
  FUZZ_CHECK(io_ok(m.io));
}

void check_command(Version v, std::span<const std::uint8_t> b) {
  CommandData c;
  if (decode_command(v, b, c) != DecodeStatus::Ok) return;
  FUZZ_CHECK(finite(c.joint_position) && finite(c.joint_torque) && finite(c.wrench));
  FUZZ_CHECK(c.has_joint_position || !c.has_torque);
  FUZZ_CHECK(io_ok(c.io));
}

// The client side: the bytes as the robot's datagram; a commanding session only on a valid message.
void check_client(Version v, std::span<const std::uint8_t> b) {
  ClientConfig cc;
  cc.version = v;
  ClientSession s(cc);
  Peer robot;
  Peer::parse("127.0.0.1", 30200, robot);
  const DatagramStatus r = s.on_datagram(b, robot, 1'000'000);
  if (r != DatagramStatus::Accepted) {
    FUZZ_CHECK(!s.may_command());
    return;
  }
  FUZZ_CHECK(finite(s.latest().measured_joint_position));
  std::array<std::uint8_t, kMaxDatagramSize> out{};
  std::size_t len = 0;
  JointArray tau{};
  const BuildStatus st = s.may_command() && s.command_mode() == ClientCommandMode::Torque
                             ? s.build_command(s.latest().measured_joint_position, tau, out, len)
                             : s.build_reply(out, len);
  if (st == BuildStatus::Ok) {
    CommandData back;
    FUZZ_CHECK(decode_command(v, std::span<const std::uint8_t>(out.data(), len), back) == DecodeStatus::Ok);
    FUZZ_CHECK(back.reflected_sequence == s.latest().sequence);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> b(data, size);
  for (Version v : kAllVersions) {
    check_monitoring(v, b);
    check_command(v, b);
    check_client(v, b);
  }
  return 0;
}
