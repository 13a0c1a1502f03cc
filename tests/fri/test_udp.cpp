// UdpSocket and Peer on the loopback interface: send/receive, WouldBlock, Truncated, the
// start-up wait, and a whole FRI exchange (robot session <-> client session) over two sockets in
// one process. Time in the sessions is simulated (1 ms per cycle) so nothing depends on timing.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "alloc_counter.hpp"
#include "fixtures.hpp"
#include "fri/client_session.hpp"
#include "fri/robot_session.hpp"
#include "fri/udp.hpp"

using namespace fri;
using namespace std::chrono_literals;

namespace {
struct Pair : ::testing::Test {
  UdpSocket a, b;
  Peer pa, pb;
  void SetUp() override {
    ASSERT_TRUE(a.open("127.0.0.1", 0)) << a.last_error();
    ASSERT_TRUE(b.open("127.0.0.1", 0)) << b.last_error();
    ASSERT_TRUE(a.local(pa));
    ASSERT_TRUE(b.local(pb));
  }
  // Receive one datagram, waiting generously (the machine is busy; no timing is asserted).
  SocketStatus recv(UdpSocket& s, std::span<std::uint8_t> buf, std::size_t& len, Peer& from) {
    if (s.wait_readable(5s) != SocketStatus::Ok) return SocketStatus::Error;
    return s.recv_from(buf, len, from);
  }
};
}  // namespace

TEST(FriPeer, ParseCompareAndPrint) {
  Peer p, q, r;
  ASSERT_TRUE(Peer::parse("192.170.10.2", 30200, p));
  EXPECT_STREQ(p.to_string().data(), "192.170.10.2:30200");
  EXPECT_EQ(p.port(), 30200);
  EXPECT_EQ(p.address(), 0xC0AA0A02u);
  ASSERT_TRUE(Peer::parse("192.170.10.2", 30200, q));
  ASSERT_TRUE(Peer::parse("192.170.10.2", 30201, r));
  EXPECT_TRUE(p == q);
  EXPECT_FALSE(p == r);
  EXPECT_FALSE(Peer::parse("192.170.10", 1, r));
  EXPECT_FALSE(Peer::parse("robot.local", 1, r));  // no name lookup
  EXPECT_FALSE(Peer::parse(nullptr, 1, r));
  EXPECT_FALSE(Peer{}.valid());
  ASSERT_TRUE(Peer::parse("255.255.255.255", 65535, r));
  EXPECT_STREQ(r.to_string().data(), "255.255.255.255:65535");
}

TEST_F(Pair, SendReceiveAndWouldBlock) {
  std::array<std::uint8_t, 64> buf{};
  std::size_t len = 99;
  Peer from;
  EXPECT_EQ(a.recv_from(buf, len, from), SocketStatus::WouldBlock);
  EXPECT_EQ(len, 0u);
  EXPECT_EQ(a.wait_readable(1ms), SocketStatus::WouldBlock);  // nothing sent: times out

  const std::uint8_t msg[] = {1, 2, 3, 4, 5};
  ASSERT_EQ(b.send_to(msg, pa), SocketStatus::Ok);
  ASSERT_EQ(recv(a, buf, len, from), SocketStatus::Ok);
  EXPECT_EQ(len, sizeof msg);
  EXPECT_EQ(std::memcmp(buf.data(), msg, sizeof msg), 0);
  EXPECT_TRUE(from == pb) << from.to_string().data() << " vs " << pb.to_string().data();
  EXPECT_EQ(a.recv_from(buf, len, from), SocketStatus::WouldBlock);
}

TEST_F(Pair, OversizedDatagramIsReportedTruncated) {
  std::vector<std::uint8_t> big(100, 7);
  ASSERT_EQ(b.send_to(big, pa), SocketStatus::Ok);
  std::array<std::uint8_t, 10> small{};
  std::size_t len = 0;
  Peer from;
  EXPECT_EQ(recv(a, small, len, from), SocketStatus::Truncated);
  EXPECT_EQ(len, small.size());
  EXPECT_EQ(a.recv_from(small, len, from), SocketStatus::WouldBlock);  // the rest is gone
}

TEST_F(Pair, BindErrorsAndMove) {
  UdpSocket c;
  EXPECT_FALSE(c.open("127.0.0.1", pa.port()));  // in use
  EXPECT_NE(c.last_error(), 0);
  EXPECT_FALSE(c.is_open());
  EXPECT_FALSE(c.open("not-an-ip", 0));
  UdpSocket moved(std::move(a));
  EXPECT_FALSE(a.is_open());
  ASSERT_TRUE(moved.is_open());
  const std::uint8_t one[] = {42};
  ASSERT_EQ(b.send_to(one, pa), SocketStatus::Ok);
  std::array<std::uint8_t, 4> buf{};
  std::size_t len = 0;
  Peer from;
  EXPECT_EQ(recv(moved, buf, len, from), SocketStatus::Ok);
  EXPECT_EQ(buf[0], 42);
}

struct PairV : Pair, ::testing::WithParamInterface<Version> {};
INSTANTIATE_TEST_SUITE_P(Versions, PairV, ::testing::ValuesIn(kAllVersions),
                         [](const auto& info) { return fri_test::version_name(info.param); });

// robot = socket a, controller = socket b: the full session over the loopback, in each version.
TEST_P(PairV, FriExchangeOverLoopback) {
  RobotSessionConfig rc;
  rc.version = GetParam();
  ClientConfig cc;
  cc.version = GetParam();
  RobotSession robot(pb, rc);
  ClientSession client(cc);
  robot.start();
  MonitoringData meas = fri_test::sample_monitoring(41, GetParam());
  const JointArray tau{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  std::array<std::uint8_t, kMaxDatagramSize> rbuf{}, cbuf{};
  int active_cycles = 0;
  std::int64_t now = 0;
  long allocations = 0;
  for (int k = 0; k < 300; ++k) {
    now += 1'000'000;
    testing_support::AllocationScope scope;
    std::size_t len = 0;
    ASSERT_EQ(robot.build_monitoring(meas, now, rbuf, len), EncodeStatus::Ok);
    ASSERT_EQ(a.send_to(std::span(rbuf.data(), len), pb), SocketStatus::Ok);

    Peer from;
    ASSERT_EQ(b.wait_readable(5s), SocketStatus::Ok);
    ASSERT_EQ(b.recv_from(cbuf, len, from), SocketStatus::Ok);
    ASSERT_EQ(client.on_datagram(std::span(cbuf.data(), len), from, now), DatagramStatus::Accepted);
    const BuildStatus bs = client.may_command()
                               ? client.build_command(client.latest().measured_joint_position, tau, cbuf, len)
                               : client.build_reply(cbuf, len);
    ASSERT_EQ(bs, BuildStatus::Ok);
    ASSERT_EQ(b.send_to(std::span(cbuf.data(), len), client.robot()), SocketStatus::Ok);

    ASSERT_EQ(a.wait_readable(5s), SocketStatus::Ok);
    ASSERT_EQ(a.recv_from(rbuf, len, from), SocketStatus::Ok);
    ASSERT_EQ(robot.on_command(std::span(rbuf.data(), len), from, now + 100'000), CommandResult::Accepted);
    allocations += scope.stop();
    if (robot.torque_command()) {
      ++active_cycles;
      EXPECT_EQ(*robot.torque_command(), tau);
    }
  }
  EXPECT_EQ(allocations, 0);  // sockets and sessions: no heap in the loop
  EXPECT_EQ(robot.state(), SessionState::CommandingActive);
  EXPECT_GT(active_cycles, 100);
  EXPECT_TRUE(client.robot() == pa);
  EXPECT_EQ(client.counters().lost + client.counters().malformed + client.counters().foreign, 0u);
  EXPECT_EQ(robot.counters().commands_received, 300u);
}
