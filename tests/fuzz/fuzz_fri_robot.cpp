// The robot side (fri::RobotSession, iiwa-robot-sim's) really commanding: the session is walked to
// COMMANDING_ACTIVE once, then every input is a client datagram (first byte: the version, the rest:
// the bytes). The raw bytes go to on_command; a decodable command is also sent re-sequenced (its
// reflected sequence the robot's latest, so it reaches the torque path). Invariants: the applied
// torque is never non-finite and only ever becomes the torque of a command that decoded.
#include <array>
#include <cmath>
#include <fri/codec.hpp>
#include <fri/robot_session.hpp>
#include <optional>

#include "../fri/loop.hpp"
#include "fuzz_target.hpp"

namespace {

using namespace fri;

bool finite(const JointArray& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

struct Rig {
  fri_test::Loop loop;
  explicit Rig(Version v) : loop(fri_test::robot_config(v)) {
    loop.robot.start();
    loop.run_until(SessionState::CommandingActive);
  }
  // One cycle: a monitoring message, then the client's datagram; the torque may change only to the
  // decoded command's.
  void feed(Version v, std::span<const std::uint8_t> bytes) {
    std::array<std::uint8_t, kMaxDatagramSize> out{};
    std::size_t len = 0;
    loop.robot.build_monitoring(loop.meas, loop.now += fri_test::Loop::kMs, out, len);
    CommandData expected;
    const bool decodes = decode_command(v, bytes, expected) == DecodeStatus::Ok;
    const std::optional<JointArray> before =
        loop.robot.torque_command() ? std::optional<JointArray>(*loop.robot.torque_command()) : std::nullopt;
    const bool was_active = loop.robot.state() == SessionState::CommandingActive;
    const CommandResult r = loop.robot.on_command(bytes, loop.client_peer, loop.now);
    const JointArray* after = loop.robot.torque_command();
    if (after) FUZZ_CHECK(finite(*after));
    if (r == CommandResult::Accepted && was_active && expected.has_torque) {
      FUZZ_CHECK(decodes && after != nullptr && *after == expected.joint_torque);
    } else if (r != CommandResult::Accepted) {
      FUZZ_CHECK((after != nullptr) == before.has_value());
      if (after) FUZZ_CHECK(*after == *before);
    }
  }
  void keep_commanding() {
    if (loop.robot.state() == SessionState::CommandingActive) return;
    loop.robot.request_commanding(true);
    loop.run_until(SessionState::CommandingActive, 2000);
  }
};

Rig& rig(Version v) {
  static Rig rigs[kNumVersions] = {Rig(Version::V1_15), Rig(Version::V2_5), Rig(Version::V2_7)};
  return rigs[static_cast<std::size_t>(v)];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Version v = kAllVersions[data[0] % kNumVersions];
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  Rig& r = rig(v);
  r.feed(v, bytes);
  CommandData c;
  if (decode_command(v, bytes, c) == DecodeStatus::Ok) {  // the same command, now reflecting this cycle
    c.sequence += 1'000'000;
    c.reflected_sequence = r.loop.robot.sequence();
    std::array<std::uint8_t, kMaxDatagramSize> out{};
    std::size_t len = 0;
    if (encode_command(v, c, out, len) == EncodeStatus::Ok) r.feed(v, std::span<const std::uint8_t>(out.data(), len));
  }
  r.keep_commanding();
  return 0;
}
