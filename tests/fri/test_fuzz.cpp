// Fuzz-ish robustness of the decoders and sessions: 20000 random byte strings and random
// mutations of valid datagrams (fixed seed). Must never crash, and an Ok decode must never carry
// a non-finite value or an out-of-range enum.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "fixtures.hpp"
#include "fri/client_session.hpp"
#include "fri/codec.hpp"
#include "fri/robot_session.hpp"
#include "wire.hpp"

using namespace fri;

namespace {

bool finite(const JointArray& a) {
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

}  // namespace

TEST(FriFuzz, DecodersNeverAcceptNonFiniteOrBadEnums) {
  std::mt19937_64 rng(20240607);
  std::vector<std::uint8_t> mon(kMaxMonitoringMessageSize), cmd(kMaxCommandMessageSize);
  std::size_t len = 0;
  ASSERT_EQ(encode_monitoring(fri_test::sample_monitoring(), mon, len), EncodeStatus::Ok);
  mon.resize(len);
  ASSERT_EQ(encode_command(fri_test::sample_command(), cmd, len), EncodeStatus::Ok);
  cmd.resize(len);
  const std::vector<std::uint8_t> seeds[] = {mon, cmd, fri_test::monitoring({}).b, fri_test::command({}).b};

  Peer robot, client;
  ASSERT_TRUE(Peer::parse("127.0.0.1", 30200, robot));
  ASSERT_TRUE(Peer::parse("127.0.0.1", 30201, client));
  ClientSession cs;
  RobotSession rs(client);
  rs.start();

  std::size_t ok_mon = 0, ok_cmd = 0;
  constexpr int kCases = 20000;
  for (int i = 0; i < kCases; ++i) {
    std::vector<std::uint8_t> b;
    if (i % 4 == 0) {  // random bytes, any length up to beyond the limit
      b.resize(rng() % (kMaxDatagramSize + 64));
      for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    } else {
      b = mutate(seeds[rng() % 4], rng);
    }
    MonitoringData m;
    if (decode_monitoring(b, m) == DecodeStatus::Ok) {
      ++ok_mon;
      ASSERT_TRUE(finite(m.measured_joint_position) && finite(m.measured_torque) && finite(m.commanded_torque) &&
                  finite(m.external_torque) && finite(m.ipo_joint_position))
          << "case " << i;
      ASSERT_LE(static_cast<int>(m.session_state), kMaxSessionState);
      ASSERT_LE(static_cast<int>(m.quality), kMaxQuality);
      ASSERT_LE(static_cast<int>(m.client_command_mode), kMaxClientCommandMode);
    }
    CommandData c;
    if (decode_command(b, c) == DecodeStatus::Ok) {
      ++ok_cmd;
      ASSERT_TRUE(finite(c.joint_position) && finite(c.joint_torque)) << "case " << i;
      ASSERT_TRUE(c.has_joint_position || !c.has_torque) << "case " << i;
    }
    cs.on_datagram(b, robot, 1'000'000LL * i);
    rs.on_command(b, client, 1'000'000LL * i);
    if (cs.may_command()) {
      ASSERT_TRUE(finite(cs.latest().measured_joint_position));
    }
    if (const JointArray* tau = rs.torque_command()) {
      ASSERT_TRUE(finite(*tau));
    }
  }
  // The mutations are not all fatal: some decodes succeed (the test exercises the Ok path too).
  EXPECT_GT(ok_mon, 100u);
  EXPECT_GT(ok_cmd, 100u);
  const auto& k = cs.counters();
  EXPECT_EQ(k.received, static_cast<std::uint64_t>(kCases));
  EXPECT_EQ(k.received, k.accepted + k.foreign + k.malformed + k.duplicate + k.out_of_order);
  std::uint64_t sum = 0;
  for (auto v : k.malformed_by_reason) sum += v;
  EXPECT_EQ(sum, k.malformed);
  EXPECT_EQ(k.malformed_by_reason[static_cast<std::size_t>(DecodeStatus::Ok)], 0u);
}
