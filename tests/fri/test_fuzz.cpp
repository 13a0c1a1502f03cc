// Fuzz-ish robustness of the decoders and sessions, for each version: random byte strings and
// random mutations of valid datagrams (fixed seeds). Never a crash; an Ok decode never carries a
// non-finite value, an out-of-range enum or an inconsistent IO value. On the robot side the
// session is really commanding (walked to COMMANDING_ACTIVE first, and every fuzzed command
// reflects a sequence it sent), so decodable commands reach the torque path: the torque applied
// is never non-finite, and it changes only to the torque of a command that decodes.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "fixtures.hpp"
#include "fri/client_session.hpp"
#include "fri/codec.hpp"
#include "fri/robot_session.hpp"
#include "loop.hpp"
#include "wire.hpp"

using namespace fri;

namespace {

template <std::size_t N>
bool finite(const std::array<double, N>& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

std::vector<std::uint8_t> mutate(std::vector<std::uint8_t> b, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return n ? static_cast<std::size_t>(rng() % n) : 0; };
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !b.empty(); ++e) {
    switch (rng() % 7) {
      case 0: b[pick(b.size())] ^= static_cast<std::uint8_t>(1u << (rng() % 8)); break;    // bit flip
      case 1: b[pick(b.size())] = static_cast<std::uint8_t>(rng()); break;                 // byte
      case 2: b.resize(pick(b.size())); break;                                             // truncate
      case 3: b.insert(b.begin() + static_cast<long>(pick(b.size())), static_cast<std::uint8_t>(rng())); break;
      case 4: b.erase(b.begin() + static_cast<long>(pick(b.size()))); break;
      case 5: {  // write a NaN / Inf over 8 bytes
        const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::signaling_NaN()};
        if (b.size() >= 8) std::memcpy(&b[pick(b.size() - 7)], &bad[rng() % 4], 8);
        break;
      }
      case 6: {  // duplicate a slice
        const std::size_t at = pick(b.size()), n = pick(std::min<std::size_t>(b.size() - at, 64) + 1);
        std::vector<std::uint8_t> slice(b.begin() + static_cast<long>(at), b.begin() + static_cast<long>(at + n));
        b.insert(b.begin() + static_cast<long>(pick(b.size())), slice.begin(), slice.end());
        break;
      }
    }
  }
  return b;
}

// A 2.7 frame is checked before anything else: re-frame a mutated message half of the time, so
// the mutations reach the protobuf decoder in 2.7 too.
std::vector<std::uint8_t> mutate_datagram(Version v, const std::vector<std::uint8_t>& d, std::mt19937_64& rng) {
  if (!is_framed(v) || rng() % 2) return mutate(d, rng);
  return fri_test::framed(mutate(std::vector<std::uint8_t>(d.begin() + 4, d.end() - 4), rng));
}

bool io_ok(const IoList& l) {
  if (l.count > kMaxIoValues) return false;
  for (std::size_t i = 0; i < l.count; ++i)
    if (!io_value_consistent(l.values[i]) || (l.values[i].has_analog && !std::isfinite(l.values[i].analog))) return false;
  return true;
}

// The valid datagrams the mutations start from: the sample messages, and messages with IO values,
// a transformation and a wrench.
std::array<std::vector<std::uint8_t>, 4> decoder_seeds(Version v) {
  fri_test::MonSpec spec;
  spec.io = {fri_test::io_value("a", 2, 1, false, 0, true, 0.5), fri_test::io_value("b", 0, 0, true, 1, false, 0)};
  spec.transformations = {fri_test::transformation("t", v == Version::V1_15 ? 12 : 7)};
  fri_test::CmdSpec cspec;
  cspec.n_wrench = 6;
  cspec.io = {fri_test::io_value("o", 1, 1, true, 5, false, 0)};
  return {fri_test::encoded(v, fri_test::sample_monitoring(41, v)), fri_test::encoded(v, fri_test::sample_command()),
          fri_test::datagram(v, fri_test::monitoring(spec)), fri_test::datagram(v, fri_test::command(cspec))};
}

// Case i of the decoder fuzzing: every 4th random bytes of any length up to beyond the limit, the
// others a mutation of one of the seeds.
std::vector<std::uint8_t> decoder_input(Version v, int i, const std::array<std::vector<std::uint8_t>, 4>& seeds,
                                        std::mt19937_64& rng) {
  std::vector<std::uint8_t> b;
  if (i % 4 == 0) {
    b.resize(rng() % (kMaxDatagramSize + 64));
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  } else {
    b = mutate_datagram(v, seeds[rng() % 4], rng);
  }
  return b;
}

// What an Ok decode (by the decoder of version w) of case i may carry: finite values, enums in
// range, a full or empty drive state list and consistent IO values.
void assert_monitoring_sane(const MonitoringData& m, Version w, int i) {
  ASSERT_TRUE(finite(m.measured_joint_position) && finite(m.measured_torque) && finite(m.commanded_torque) &&
              finite(m.external_torque) && finite(m.ipo_joint_position) && finite(m.commanded_joint_position) &&
              finite(m.external_force) && std::isfinite(m.tracking_performance))
      << "case " << i;
  ASSERT_LE(static_cast<int>(m.session_state), kMaxSessionState);
  ASSERT_LE(static_cast<int>(m.quality), kMaxQuality);
  ASSERT_LE(static_cast<int>(m.client_command_mode), max_client_command_mode(w));
  ASSERT_LE(static_cast<int>(m.robot_info.safety_state), kMaxSafetyState);
  ASSERT_TRUE(m.robot_info.drive_state_count == 0 || m.robot_info.drive_state_count == kNumJoints);
  ASSERT_TRUE(io_ok(m.io)) << "case " << i;
}

// The same for an Ok command decode: finite values, no torque without a joint position, good IO.
void assert_command_sane(const CommandData& c, int i) {
  ASSERT_TRUE(finite(c.joint_position) && finite(c.joint_torque) && finite(c.wrench)) << "case " << i;
  ASSERT_TRUE(c.has_joint_position || !c.has_torque) << "case " << i;
  ASSERT_TRUE(io_ok(c.io)) << "case " << i;
}

// The client counted each of the `cases` datagrams once, and each malformed one once by its reason
// (never Ok).
void expect_client_counters_add_up(const ClientCounters& k, int cases) {
  EXPECT_EQ(k.received, static_cast<std::uint64_t>(cases));
  EXPECT_EQ(k.received, k.accepted + k.foreign + k.malformed + k.duplicate + k.out_of_order);
  std::uint64_t sum = 0;
  for (auto n : k.malformed_by_reason) sum += n;
  EXPECT_EQ(sum, k.malformed);
  EXPECT_EQ(k.malformed_by_reason[static_cast<std::size_t>(DecodeStatus::Ok)], 0u);
}

// Commands for a commanding robot session (fri_test::Loop) of version v: valid torque commands
// reflecting the robot's latest sequence, and fuzzed ones made from them.
struct CommandFuzz {
  Version v;
  fri_test::Loop& l;
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> torque{-50.0, 50.0}, dq{-0.04, 0.04};
  std::uint32_t cseq = 1'000'000;

  // A valid command near the robot's interpolator position, with a random torque; it reflects the
  // latest sequence, or (1 in 8) one up to 3 before it.
  CommandData clean_command() {
    CommandData clean;
    clean.sequence = ++cseq;
    clean.reflected_sequence = l.robot.sequence() - (rng() % 8 == 0 ? static_cast<std::uint32_t>(rng() % 4) : 0u);
    clean.has_joint_position = clean.has_torque = true;
    for (std::size_t j = 0; j < kNumJoints; ++j) {
      clean.joint_position[j] = l.meas.ipo_joint_position[j] + dq(rng);
      clean.joint_torque[j] = torque(rng);
    }
    return clean;
  }

  // Case i: every 10th up to 199 copies of one random byte, the others a mutation of `clean`'s
  // datagram.
  std::vector<std::uint8_t> fuzzed(const CommandData& clean, int i) {
    return i % 10 == 0 ? std::vector<std::uint8_t>(rng() % 200, static_cast<std::uint8_t>(rng()))
                       : mutate_datagram(v, fri_test::encoded(v, clean), rng);
  }

  // Keeps the session commanding: a clean command reflecting this cycle (also after an accepted
  // fuzzed one, which may reflect an older cycle or carry no torque); if the session left
  // COMMANDING_ACTIVE anyway (e.g. accepted commands without torque timed out), a new walk to it,
  // counted in `rewalks`.
  void keep_commanding(CommandData clean, int i, int& rewalks) {
    clean.sequence = ++cseq;
    clean.reflected_sequence = l.robot.sequence();
    l.robot.on_command(fri_test::encoded(v, clean), l.client_peer, l.now);
    if (l.robot.state() != SessionState::CommandingActive) {
      ++rewalks;
      l.robot.request_commanding(true);
      ASSERT_GT(l.run_until(SessionState::CommandingActive, 2000), 0) << "case " << i;
    }
  }
};

// An accepted torque command in COMMANDING_ACTIVE (case i): it decoded, and the torque applied is
// exactly the decoded one.
void assert_decoded_torque_applied(DecodeStatus ds, const JointArray* after, const CommandData& expected, int i) {
  ASSERT_EQ(ds, DecodeStatus::Ok) << "case " << i;
  ASSERT_NE(after, nullptr) << "case " << i;
  ASSERT_EQ(*after, expected.joint_torque) << "case " << i;  // exactly the decoded command
}

// Any other command (case i, result r): the torque applied is the one before.
void assert_torque_unchanged(const JointArray* after, const std::optional<JointArray>& before, CommandResult r, int i) {
  ASSERT_EQ(after != nullptr, before.has_value()) << "case " << i << " " << to_string(r);
  if (after) {
    ASSERT_EQ(*after, *before) << "case " << i;
  }
}

struct Fuzz : ::testing::TestWithParam<Version> {};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Versions, Fuzz, ::testing::ValuesIn(kAllVersions),
                         [](const auto& info) { return fri_test::version_name(info.param); });

TEST_P(Fuzz, DecodersNeverAcceptNonFiniteBadEnumsOrBadIo) {
  const Version v = GetParam();
  std::mt19937_64 rng(20240607 + static_cast<int>(v));
  const auto seeds = decoder_seeds(v);
  Peer robot;
  ASSERT_TRUE(Peer::parse("127.0.0.1", 30200, robot));
  ClientSession cs(fri_test::client_config(v));

  std::size_t ok_mon = 0, ok_cmd = 0;
  constexpr int kCases = 20000;
  for (int i = 0; i < kCases; ++i) {
    const std::vector<std::uint8_t> b = decoder_input(v, i, seeds, rng);
    for (Version w : kAllVersions) {  // every decoder, not just the version's
      MonitoringData m;
      if (decode_monitoring(w, b, m) == DecodeStatus::Ok) {
        ok_mon += w == v;
        ASSERT_NO_FATAL_FAILURE(assert_monitoring_sane(m, w, i));
      }
      CommandData c;
      if (decode_command(w, b, c) == DecodeStatus::Ok) {
        ok_cmd += w == v;
        ASSERT_NO_FATAL_FAILURE(assert_command_sane(c, i));
      }
    }
    cs.on_datagram(b, robot, 1'000'000LL * i);
    if (cs.may_command()) {
      ASSERT_TRUE(finite(cs.latest().measured_joint_position));
    }
  }
  // The mutations are not all fatal: some decodes succeed (the test exercises the Ok path too).
  EXPECT_GT(ok_mon, 100u);
  EXPECT_GT(ok_cmd, 100u);
  expect_client_counters_add_up(cs.counters(), kCases);
}

// The robot side must be really commanding, so a decodable command reaches the torque path. Each
// fuzzed command is a mutation of a valid torque command reflecting the robot's latest sequence;
// after it a clean command keeps the session in COMMANDING_ACTIVE.
TEST_P(Fuzz, CommandingRobotAppliesOnlyDecodedFiniteTorques) {
  const Version v = GetParam();
  fri_test::Loop l(fri_test::robot_config(v));
  CommandFuzz fuzz{v, l, std::mt19937_64(777 + static_cast<int>(v))};
  l.robot.start();
  ASSERT_GT(l.run_until(SessionState::CommandingActive), 0);

  std::array<std::uint8_t, kMaxDatagramSize> out{};
  std::size_t len = 0;
  int fuzzed_torques_applied = 0, rejected_non_finite = 0, rewalks = 0;
  constexpr int kCases = 20000;
  for (int i = 0; i < kCases; ++i) {
    ASSERT_EQ(l.robot.build_monitoring(l.meas, l.now += fri_test::Loop::kMs, out, len), EncodeStatus::Ok);
    const CommandData clean = fuzz.clean_command();
    const std::vector<std::uint8_t> b = fuzz.fuzzed(clean, i);
    CommandData expected;
    const DecodeStatus ds = decode_command(v, b, expected);
    rejected_non_finite += ds == DecodeStatus::NonFinite;
    const bool was_active = l.robot.state() == SessionState::CommandingActive;
    const std::optional<JointArray> before =
        l.robot.torque_command() ? std::optional<JointArray>(*l.robot.torque_command()) : std::nullopt;

    const CommandResult r = l.robot.on_command(b, l.client_peer, l.now);

    const JointArray* after = l.robot.torque_command();
    if (after) {
      ASSERT_TRUE(finite(*after)) << "case " << i;  // never a non-finite torque
    }
    if (r == CommandResult::Accepted && was_active && expected.has_torque) {
      ASSERT_NO_FATAL_FAILURE(assert_decoded_torque_applied(ds, after, expected, i));
      ++fuzzed_torques_applied;
    } else {
      // nothing else changes the applied torque
      ASSERT_NO_FATAL_FAILURE(assert_torque_unchanged(after, before, r, i));
    }
    ASSERT_NO_FATAL_FAILURE(fuzz.keep_commanding(clean, i, rewalks));
  }
  // The torque path is reached by fuzzed commands, and NaN/Inf commands were among them.
  EXPECT_GT(fuzzed_torques_applied, kCases / 40);
  EXPECT_GT(rejected_non_finite, 50);
  EXPECT_LE(rewalks, 5);
  const RobotCounters& k = l.robot.counters();
  std::uint64_t sum = 0;
  for (auto n : k.malformed_by_reason) sum += n;
  EXPECT_EQ(sum, k.malformed);
  EXPECT_GT(k.malformed, static_cast<std::uint64_t>(kCases / 4));
}
