// ClientSession (controller side): peer lock, validation, sequence tracking (lost, duplicate,
// out-of-order, late, resync), commanding only in COMMANDING_ACTIVE, connection loss, no heap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "fixtures.hpp"
#include "fri/client_session.hpp"

using namespace fri;

namespace {

constexpr std::int64_t kMs = 1'000'000;

std::vector<std::uint8_t> mon_bytes(std::uint32_t seq, SessionState s = SessionState::CommandingActive,
                                    Quality q = Quality::Excellent) {
  MonitoringData m = fri_test::sample_monitoring(seq);
  m.session_state = s;
  m.quality = q;
  std::vector<std::uint8_t> b(kMaxMonitoringMessageSize);
  std::size_t len = 0;
  EXPECT_EQ(encode_monitoring(m, b, len), EncodeStatus::Ok);
  b.resize(len);
  return b;
}

Peer peer(const char* ip, std::uint16_t port) {
  Peer p;
  EXPECT_TRUE(Peer::parse(ip, port, p));
  return p;
}

struct ClientFixture : ::testing::Test {
  Peer robot = peer("192.170.10.2", 30200);
  Peer other = peer("192.170.10.3", 30200);
  ClientSession cs;
  std::array<std::uint8_t, kMaxCommandMessageSize> out{};
  std::size_t len = 0;

  RxStatus feed(std::uint32_t seq, std::int64_t t, SessionState s = SessionState::CommandingActive) {
    return cs.on_datagram(mon_bytes(seq, s), robot, t);
  }
};

}  // namespace

TEST_F(ClientFixture, LocksOntoTheFirstValidRobotAndDropsForeignPeers) {
  const std::vector<std::uint8_t> garbage{1, 2, 3};
  EXPECT_EQ(cs.on_datagram(garbage, other, 0), RxStatus::Invalid);  // garbage does not lock
  EXPECT_FALSE(cs.locked());
  EXPECT_EQ(feed(1, 1 * kMs), RxStatus::Accepted);
  ASSERT_TRUE(cs.locked());
  EXPECT_TRUE(cs.robot() == robot);
  EXPECT_EQ(cs.on_datagram(mon_bytes(2, SessionState::MonitoringWait), other, 2 * kMs), RxStatus::Foreign);
  Peer same_ip_other_port = peer("192.170.10.2", 30201);
  EXPECT_EQ(cs.on_datagram(mon_bytes(3), same_ip_other_port, 2 * kMs), RxStatus::Foreign);
  EXPECT_EQ(cs.counters().foreign, 2u);
  EXPECT_EQ(cs.latest().sequence, 1u);  // the foreign message was not used
  EXPECT_EQ(cs.session_state(), SessionState::CommandingActive);
  EXPECT_EQ(feed(2, 2 * kMs), RxStatus::Accepted);
  EXPECT_EQ(cs.counters().lost, 0u);
  cs.reset();
  EXPECT_FALSE(cs.locked());
  EXPECT_EQ(cs.on_datagram(mon_bytes(7), other, 3 * kMs), RxStatus::Accepted);
  EXPECT_TRUE(cs.robot() == other);
}

TEST_F(ClientFixture, SequenceTracking) {
  std::int64_t t = 0;
  auto next = [&] { return t += kMs; };
  EXPECT_EQ(feed(100, next()), RxStatus::Accepted);
  EXPECT_EQ(feed(101, next()), RxStatus::Accepted);
  EXPECT_EQ(feed(104, next()), RxStatus::Accepted);  // 102, 103 lost
  EXPECT_EQ(feed(104, next()), RxStatus::Duplicate);
  EXPECT_EQ(feed(103, next()), RxStatus::OutOfOrder);
  EXPECT_EQ(feed(102, next()), RxStatus::OutOfOrder);
  EXPECT_EQ(cs.latest().sequence, 104u);
  EXPECT_EQ(feed(105, next()), RxStatus::Accepted);
  EXPECT_EQ(feed(110, next()), RxStatus::Accepted);  // 106..109 lost
  const auto& k = cs.counters();
  EXPECT_EQ(k.accepted, 5u);
  EXPECT_EQ(k.lost, 6u);
  EXPECT_EQ(k.duplicate, 1u);
  EXPECT_EQ(k.out_of_order, 2u);
  EXPECT_EQ(k.resyncs, 0u);
  // Datagrams arrive 1 ms apart, but 105 comes 4 ms after the last *accepted* one (104): late.
  EXPECT_EQ(k.late, 1u);
}

TEST_F(ClientFixture, SequenceWrapsAndResyncs) {
  EXPECT_EQ(feed(0xFFFFFFFEu, 1 * kMs), RxStatus::Accepted);
  EXPECT_EQ(feed(0xFFFFFFFFu, 2 * kMs), RxStatus::Accepted);
  EXPECT_EQ(feed(0u, 3 * kMs), RxStatus::Accepted);  // wrap is in order
  EXPECT_EQ(feed(2u, 4 * kMs), RxStatus::Accepted);
  EXPECT_EQ(cs.counters().lost, 1u);
  EXPECT_EQ(feed(0xFFFFFFF0u, 5 * kMs), RxStatus::OutOfOrder);  // 18 back: old message
  EXPECT_EQ(feed(2u - 5000u, 6 * kMs), RxStatus::Accepted);  // robot restarted
  EXPECT_EQ(cs.counters().resyncs, 1u);
  EXPECT_EQ(feed(2u - 4999u, 7 * kMs), RxStatus::Accepted);
  EXPECT_EQ(cs.counters().lost, 1u);
}

TEST_F(ClientFixture, LateArrivals) {
  // send period 1 ms, late_factor 1.5: a gap above 1.5 ms is late.
  EXPECT_EQ(feed(1, 10 * kMs), RxStatus::Accepted);
  EXPECT_EQ(feed(2, 11 * kMs + 400'000), RxStatus::Accepted);  // 1.4 ms
  EXPECT_EQ(cs.counters().late, 0u);
  EXPECT_EQ(feed(3, 13 * kMs), RxStatus::Accepted);  // 1.6 ms
  EXPECT_EQ(cs.counters().late, 1u);
  EXPECT_EQ(feed(4, 13 * kMs + 100'000), RxStatus::Accepted);  // early is fine
  EXPECT_EQ(cs.counters().late, 1u);
}

TEST_F(ClientFixture, CommandsOnlyInCommandingActive) {
  const JointArray q = fri_test::sample_monitoring().measured_joint_position;
  const JointArray tau{1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NoMessage);
  EXPECT_EQ(cs.build_reply(out, len), BuildStatus::NoMessage);
  std::uint32_t seq = 1;
  for (SessionState s : {SessionState::Idle, SessionState::MonitoringWait, SessionState::MonitoringReady,
                         SessionState::CommandingWait}) {
    ASSERT_EQ(feed(seq, seq * kMs, s), RxStatus::Accepted);
    EXPECT_FALSE(cs.may_command()) << to_string(s);
    EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NotCommanding) << to_string(s);
    EXPECT_EQ(len, 0u);
    ASSERT_EQ(cs.build_reply(out, len), BuildStatus::Ok);
    CommandData c;
    ASSERT_EQ(decode_command(std::span(out.data(), len), c), DecodeStatus::Ok);
    EXPECT_FALSE(c.has_torque);
    EXPECT_EQ(c.reflected_sequence, seq);
    // In COMMANDING_WAIT the reply holds the robot's interpolator position.
    EXPECT_EQ(c.has_joint_position, s == SessionState::CommandingWait) << to_string(s);
    if (c.has_joint_position) {
      EXPECT_EQ(c.joint_position, fri_test::sample_monitoring().ipo_joint_position);
    }
    ++seq;
  }
  ASSERT_EQ(feed(seq, seq * kMs), RxStatus::Accepted);
  EXPECT_TRUE(cs.may_command());
  JointArray bad_tau = tau;
  bad_tau[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cs.build_command(q, bad_tau, out, len), BuildStatus::NonFinite);
  std::array<std::uint8_t, 8> tiny{};
  EXPECT_EQ(cs.build_command(q, tau, tiny, len), BuildStatus::BufferTooSmall);
  ASSERT_EQ(cs.build_command(q, tau, out, len), BuildStatus::Ok);
  CommandData c;
  ASSERT_EQ(decode_command(std::span(out.data(), len), c), DecodeStatus::Ok);
  EXPECT_EQ(c.reflected_sequence, seq);
  EXPECT_EQ(c.sequence, 5u);  // our own counter: 4 replies before, +1 per answer
  EXPECT_TRUE(c.has_joint_position && c.has_torque);
  EXPECT_EQ(c.joint_position, q);
  EXPECT_EQ(c.joint_torque, tau);
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::AlreadyAnswered);
  EXPECT_EQ(cs.build_reply(out, len), BuildStatus::AlreadyAnswered);
  EXPECT_EQ(cs.counters().commands_built, 1u);
  EXPECT_EQ(cs.counters().replies_built, 4u);
}

TEST_F(ClientFixture, ConnectionLossBlocksCommandsUntilFreshCommandingActive) {
  const JointArray q{}, tau{};
  ASSERT_EQ(feed(1, 0), RxStatus::Accepted);
  EXPECT_FALSE(cs.poll_timeout(49 * kMs));
  EXPECT_TRUE(cs.may_command());
  EXPECT_TRUE(cs.poll_timeout(51 * kMs));  // 50 ms default timeout
  EXPECT_TRUE(cs.poll_timeout(52 * kMs));  // stays lost
  EXPECT_EQ(cs.counters().connection_losses, 1u);
  EXPECT_FALSE(cs.connected());
  EXPECT_FALSE(cs.may_command());
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NoMessage);
  EXPECT_EQ(cs.build_reply(out, len), BuildStatus::NoMessage);

  ASSERT_EQ(feed(60, 60 * kMs, SessionState::MonitoringReady), RxStatus::Accepted);
  EXPECT_FALSE(cs.poll_timeout(60 * kMs));
  EXPECT_TRUE(cs.connected());
  EXPECT_FALSE(cs.may_command());  // connected again, but not commanding yet
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NotCommanding);
  EXPECT_EQ(cs.counters().late, 0u);  // a loss is not a late message
  ASSERT_EQ(feed(61, 61 * kMs), RxStatus::Accepted);
  EXPECT_TRUE(cs.may_command());
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::Ok);

  // The loss is also noticed by the next datagram when nobody polled.
  ASSERT_EQ(feed(62, 200 * kMs, SessionState::MonitoringWait), RxStatus::Accepted);
  EXPECT_EQ(cs.counters().connection_losses, 2u);
  EXPECT_FALSE(cs.may_command());
}

TEST_F(ClientFixture, NonFiniteMessagesAreDroppedAndCounted) {
  ASSERT_EQ(feed(1, kMs), RxStatus::Accepted);
  MonitoringData m = fri_test::sample_monitoring(2);
  auto bytes = mon_bytes(2);
  double target = m.measured_joint_position[2], nan = std::numeric_limits<double>::quiet_NaN();
  bool patched = false;
  for (std::size_t i = 0; i + 8 <= bytes.size() && !patched; ++i)
    if (std::memcmp(&bytes[i], &target, 8) == 0) {
      std::memcpy(&bytes[i], &nan, 8);
      patched = true;
    }
  ASSERT_TRUE(patched);
  EXPECT_EQ(cs.on_datagram(bytes, robot, 2 * kMs), RxStatus::Invalid);
  EXPECT_EQ(cs.last_decode_status(), DecodeStatus::NonFinite);
  EXPECT_EQ(cs.counters().malformed, 1u);
  EXPECT_EQ(cs.counters().malformed_by_reason[static_cast<std::size_t>(DecodeStatus::NonFinite)], 1u);
  EXPECT_EQ(cs.latest().sequence, 1u);
  EXPECT_TRUE(std::isfinite(cs.latest().measured_joint_position[2]));
  // 2 was dropped as invalid, so 3 shows one lost message.
  EXPECT_EQ(feed(3, 3 * kMs), RxStatus::Accepted);
  EXPECT_EQ(cs.counters().lost, 1u);
}

TEST_F(ClientFixture, NoHeapAllocation) {
  std::vector<std::vector<std::uint8_t>> msgs;
  for (std::uint32_t s = 1; s <= 200; ++s) msgs.push_back(mon_bytes(s));
  const std::vector<std::uint8_t> garbage(50, 0xEE);
  const JointArray q{}, tau{};
  int ok = 0;
  const auto n = testing_support::allocations_during([&] {
    std::int64_t t = 0;
    for (const auto& m : msgs) {
      t += kMs;
      ok += cs.on_datagram(m, robot, t) == RxStatus::Accepted;
      ok += cs.on_datagram(garbage, robot, t) == RxStatus::Invalid;
      ok += cs.on_datagram(m, other, t) == RxStatus::Foreign;
      ok += cs.build_command(q, tau, out, len) == BuildStatus::Ok;
      ok += !cs.poll_timeout(t);
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(ok, 5 * 200);
}
