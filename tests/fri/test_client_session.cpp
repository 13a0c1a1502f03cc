// ClientSession (controller side), for each version: peer lock, validation, sequence tracking
// (lost, duplicate, out-of-order, late, robot restart with and without a silence), answers as KUKA's stock client gives them per
// state and client command mode, commanding only in COMMANDING_ACTIVE and in the mode asked,
// IO outputs, framing detection, connection loss, no heap.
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

std::vector<std::uint8_t> mon_bytes(Version v, std::uint32_t seq, SessionState s = SessionState::CommandingActive,
                                    ClientCommandMode mode = ClientCommandMode::Torque, Quality q = Quality::Excellent) {
  MonitoringData m = fri_test::sample_monitoring(seq, v);
  m.session_state = s;
  m.quality = q;
  m.client_command_mode = mode;
  return fri_test::encoded(v, m);
}

ClientConfig config_for(Version v) {
  ClientConfig c;
  c.version = v;
  return c;
}

Peer peer(const char* ip, std::uint16_t port) {
  Peer p;
  EXPECT_TRUE(Peer::parse(ip, port, p));
  return p;
}

struct ClientFixture : ::testing::TestWithParam<Version> {
  Version v = GetParam();
  Peer robot = peer("192.170.10.2", 30200);
  Peer other = peer("192.170.10.3", 30200);
  ClientSession cs{config_for(GetParam())};
  std::array<std::uint8_t, kMaxDatagramSize> out{};
  std::size_t len = 0;

  DatagramStatus feed(std::uint32_t seq, std::int64_t t, SessionState s = SessionState::CommandingActive,
                ClientCommandMode mode = ClientCommandMode::Torque) {
    return cs.on_datagram(mon_bytes(v, seq, s, mode), robot, t);
  }
  CommandData answer_decoded() {
    CommandData c;
    EXPECT_EQ(decode_command(v, std::span(out.data(), len), c), DecodeStatus::Ok);
    return c;
  }
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Versions, ClientFixture, ::testing::ValuesIn(kAllVersions),
                         [](const auto& info) { return fri_test::version_name(info.param); });

TEST_P(ClientFixture, LocksOntoTheFirstValidRobotAndDropsForeignPeers) {
  const std::vector<std::uint8_t> garbage{1, 2, 3};
  EXPECT_EQ(cs.on_datagram(garbage, other, 0), DatagramStatus::Invalid);  // garbage does not lock
  EXPECT_FALSE(cs.locked());
  EXPECT_EQ(feed(1, 1 * kMs), DatagramStatus::Accepted);
  ASSERT_TRUE(cs.locked());
  EXPECT_TRUE(cs.robot() == robot);
  EXPECT_EQ(cs.on_datagram(mon_bytes(v, 2, SessionState::MonitoringWait), other, 2 * kMs), DatagramStatus::Foreign);
  Peer same_ip_other_port = peer("192.170.10.2", 30201);
  EXPECT_EQ(cs.on_datagram(mon_bytes(v, 3), same_ip_other_port, 2 * kMs), DatagramStatus::Foreign);
  EXPECT_EQ(cs.counters().foreign, 2u);
  EXPECT_EQ(cs.latest().sequence, 1u);  // the foreign message was not used
  EXPECT_EQ(cs.session_state(), SessionState::CommandingActive);
  EXPECT_EQ(feed(2, 2 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(cs.counters().lost, 0u);
  cs.reset();
  EXPECT_FALSE(cs.locked());
  EXPECT_EQ(cs.on_datagram(mon_bytes(v, 7), other, 3 * kMs), DatagramStatus::Accepted);
  EXPECT_TRUE(cs.robot() == other);
}

TEST_P(ClientFixture, SequenceTracking) {
  std::int64_t t = 0;
  auto next = [&] { return t += 2 * kMs; };  // the sample's send period is 2 ms
  EXPECT_EQ(feed(100, next()), DatagramStatus::Accepted);
  EXPECT_EQ(feed(101, next()), DatagramStatus::Accepted);
  EXPECT_EQ(feed(104, next()), DatagramStatus::Accepted);  // 102, 103 lost
  EXPECT_EQ(feed(104, next()), DatagramStatus::Duplicate);
  EXPECT_EQ(feed(103, next()), DatagramStatus::OutOfOrder);
  EXPECT_EQ(feed(102, next()), DatagramStatus::OutOfOrder);
  EXPECT_EQ(cs.latest().sequence, 104u);
  EXPECT_EQ(feed(105, next()), DatagramStatus::Accepted);
  EXPECT_EQ(feed(110, next()), DatagramStatus::Accepted);  // 106..109 lost
  const auto& k = cs.counters();
  EXPECT_EQ(k.accepted, 5u);
  EXPECT_EQ(k.lost, 6u);
  EXPECT_EQ(k.duplicate, 1u);
  EXPECT_EQ(k.out_of_order, 2u);
  EXPECT_EQ(k.resyncs, 0u);
  // Datagrams arrive 2 ms apart, but 105 comes 8 ms after the last *accepted* one (104): late.
  EXPECT_EQ(k.late, 1u);
}

TEST_P(ClientFixture, SequenceWrapsAndAFarStaleMessageIsNeverUsed) {
  EXPECT_EQ(feed(0xFFFFFFFEu, 1 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(feed(0xFFFFFFFFu, 2 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(feed(0u, 3 * kMs), DatagramStatus::Accepted);  // wrap is in order
  EXPECT_EQ(feed(2u, 4 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(cs.counters().lost, 1u);
  EXPECT_EQ(feed(0xFFFFFFF0u, 5 * kMs), DatagramStatus::OutOfOrder);  // 18 back: old message
  // 5000 back: a restart candidate, dropped; the old stream goes on, so it was a stale message.
  EXPECT_EQ(feed(2u - 5000u, 6 * kMs), DatagramStatus::OutOfOrder);
  EXPECT_EQ(feed(3u, 7 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(cs.latest().sequence, 3u);
  EXPECT_EQ(cs.counters().resyncs, 0u);
  EXPECT_EQ(cs.counters().lost, 1u);
  EXPECT_EQ(cs.counters().out_of_order, 2u);
  EXPECT_TRUE(cs.may_command());
}

// A robot restart without a silence (its counter starts again while messages keep coming): the
// first message far behind is a candidate, the next one continuing it confirms the new session;
// the new session is not commanded before it is seen entering COMMANDING_ACTIVE, even if its
// messages claim that state. Then commanding resumes. Whatever the old counter was (>= 1000 back
// as before, and only 150 back, which the old 1000-message rule missed).
TEST_P(ClientFixture, CounterRestartWithoutSilenceIsANewSession) {
  for (const std::uint32_t last : {5000u, 150u}) {
    cs.reset();
    std::int64_t t = 0;
    auto next = [&] { return t += 2 * kMs; };
    for (std::uint32_t s = last - 3; s <= last; ++s) ASSERT_EQ(feed(s, next()), DatagramStatus::Accepted);
    ASSERT_TRUE(cs.may_command());
    const auto before = cs.counters();
    EXPECT_EQ(feed(1, next()), DatagramStatus::OutOfOrder) << last;  // candidate: not used yet
    EXPECT_EQ(cs.latest().sequence, last);
    EXPECT_TRUE(cs.may_command());
    EXPECT_EQ(feed(2, next()), DatagramStatus::Accepted) << last;  // continues the candidate: confirmed
    EXPECT_EQ(cs.latest().sequence, 2u);
    EXPECT_EQ(cs.counters().resyncs, before.resyncs + 1);
    EXPECT_EQ(cs.counters().lost, before.lost);  // nothing counted lost across the restart
    EXPECT_TRUE(cs.awaiting_activation());
    EXPECT_FALSE(cs.may_command()) << "a counter restart claiming COMMANDING_ACTIVE is not commanded";
    const JointArray q = fri_test::sample_monitoring().measured_joint_position;
    EXPECT_EQ(cs.build_command(q, JointArray{}, out, len), BuildStatus::NotCommanding);
    EXPECT_EQ(cs.build_reply(out, len), BuildStatus::Ok);  // it is still answered
    EXPECT_EQ(feed(3, next()), DatagramStatus::Accepted);
    EXPECT_FALSE(cs.may_command());
    EXPECT_EQ(feed(4, next(), SessionState::MonitoringWait), DatagramStatus::Accepted);  // the session starts over
    EXPECT_FALSE(cs.awaiting_activation());
    EXPECT_EQ(feed(5, next(), SessionState::CommandingWait), DatagramStatus::Accepted);
    EXPECT_FALSE(cs.may_command());
    EXPECT_EQ(feed(6, next()), DatagramStatus::Accepted);  // COMMANDING_ACTIVE entered
    EXPECT_TRUE(cs.may_command());
    EXPECT_EQ(cs.build_command(q, JointArray{}, out, len), BuildStatus::Ok);
  }
}

// A robot restart with a silence (the robot process or controller restarted): after the connection
// loss, the first valid message is the new baseline whatever its sequence, also only 40 behind the
// last one (within the reordering window, which without the silence would be an old message).
TEST_P(ClientFixture, RestartAfterConnectionLossIsANewBaselineWhateverItsSequence) {
  std::int64_t t = 0;
  for (std::uint32_t s = 41; s <= 50; ++s) ASSERT_EQ(feed(s, t += 2 * kMs), DatagramStatus::Accepted);
  t += 60 * kMs;  // silence > connection_timeout (50 ms)
  EXPECT_TRUE(cs.poll_timeout(t));
  EXPECT_EQ(cs.counters().connection_losses, 1u);
  EXPECT_EQ(feed(10, t += 1 * kMs, SessionState::MonitoringWait), DatagramStatus::Accepted);
  EXPECT_EQ(cs.latest().sequence, 10u);
  EXPECT_EQ(cs.counters().resyncs, 1u);
  EXPECT_TRUE(cs.connected());
  EXPECT_EQ(feed(11, t += 2 * kMs, SessionState::MonitoringWait), DatagramStatus::Accepted);
  EXPECT_EQ(feed(9, t += 2 * kMs), DatagramStatus::OutOfOrder);  // reordering rules apply again
  EXPECT_EQ(feed(12, t += 2 * kMs), DatagramStatus::Accepted);
  EXPECT_TRUE(cs.may_command());  // seen outside COMMANDING_ACTIVE first: commanded again
  EXPECT_EQ(cs.counters().lost, 0u);

  // The same restart whose first message claims COMMANDING_ACTIVE: not commanded until it is seen
  // entering that state.
  t += 60 * kMs;
  EXPECT_EQ(feed(3, t += 1 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(cs.counters().resyncs, 2u);
  EXPECT_FALSE(cs.may_command());
  // And a silence after which the counter simply continues is no restart.
  EXPECT_EQ(feed(4, t += 2 * kMs, SessionState::MonitoringReady), DatagramStatus::Accepted);
  EXPECT_EQ(feed(5, t += 2 * kMs), DatagramStatus::Accepted);
  EXPECT_TRUE(cs.may_command());
  t += 60 * kMs;
  EXPECT_EQ(feed(70, t += 1 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(cs.counters().resyncs, 2u);
  EXPECT_EQ(cs.counters().lost, 64u);  // 6 .. 69
  EXPECT_TRUE(cs.may_command());
  EXPECT_EQ(feed(70, t += 2 * kMs), DatagramStatus::Duplicate);
}

TEST_P(ClientFixture, LateArrivals) {
  // send period 2 ms, late_factor 1.5: a gap above 3 ms is late.
  EXPECT_EQ(feed(1, 10 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(feed(2, 12 * kMs + 900'000), DatagramStatus::Accepted);  // 2.9 ms
  EXPECT_EQ(cs.counters().late, 0u);
  EXPECT_EQ(feed(3, 16 * kMs), DatagramStatus::Accepted);  // 3.1 ms
  EXPECT_EQ(cs.counters().late, 1u);
  EXPECT_EQ(feed(4, 16 * kMs + 100'000), DatagramStatus::Accepted);  // early is fine
  EXPECT_EQ(cs.counters().late, 1u);
}

TEST_P(ClientFixture, CommandsOnlyInCommandingActive) {
  const JointArray q = fri_test::sample_monitoring().measured_joint_position;
  const JointArray tau{1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NoMessage);
  EXPECT_EQ(cs.build_reply(out, len), BuildStatus::NoMessage);
  std::uint32_t seq = 1;
  for (SessionState s : {SessionState::Idle, SessionState::MonitoringWait, SessionState::MonitoringReady,
                         SessionState::CommandingWait}) {
    ASSERT_EQ(feed(seq, seq * kMs, s), DatagramStatus::Accepted);
    EXPECT_FALSE(cs.may_command()) << to_string(s);
    EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NotCommanding) << to_string(s);
    EXPECT_EQ(cs.build_position_command(q, out, len), BuildStatus::NotCommanding) << to_string(s);
    EXPECT_EQ(len, 0u);
    ASSERT_EQ(cs.build_reply(out, len), BuildStatus::Ok);
    const CommandData c = answer_decoded();
    EXPECT_EQ(c.reflected_sequence, seq);
    ++seq;
  }
  ASSERT_EQ(feed(seq, seq * kMs), DatagramStatus::Accepted);
  EXPECT_TRUE(cs.may_command());
  EXPECT_EQ(cs.command_mode(), ClientCommandMode::Torque);
  JointArray bad_tau = tau;
  bad_tau[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cs.build_command(q, bad_tau, out, len), BuildStatus::NonFinite);
  std::array<std::uint8_t, 8> tiny{};
  EXPECT_EQ(cs.build_command(q, tau, tiny, len), BuildStatus::BufferTooSmall);
  EXPECT_EQ(cs.build_position_command(q, out, len), BuildStatus::WrongCommandMode);  // TORQUE asked
  ASSERT_EQ(cs.build_command(q, tau, out, len), BuildStatus::Ok);
  const CommandData c = answer_decoded();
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

// build_reply answers as KUKA's stock client does, per state, command mode and version.
TEST_P(ClientFixture, RepliesAsKukasStockClient) {
  const MonitoringData ref = fri_test::sample_monitoring(1, v);
  std::uint32_t seq = 1;
  auto reply = [&](SessionState s, ClientCommandMode m) {
    EXPECT_EQ(feed(seq, seq * kMs, s, m), DatagramStatus::Accepted);
    ++seq;
    EXPECT_EQ(cs.build_reply(out, len), BuildStatus::Ok);
    return answer_decoded();
  };
  for (ClientCommandMode m : {ClientCommandMode::Torque, ClientCommandMode::JointPosition, ClientCommandMode::Wrench}) {
    SCOPED_TRACE(to_string(m));
    CommandData c = reply(SessionState::Idle, m);
    EXPECT_FALSE(c.has_joint_position || c.has_torque || c.has_wrench);
    // monitoring: 1.x echoes commandedJointPosition, 2.x sends the header only
    for (SessionState s : {SessionState::MonitoringWait, SessionState::MonitoringReady}) {
      c = reply(s, m);
      EXPECT_EQ(c.has_joint_position, v == Version::V1_15);
      if (c.has_joint_position) {
        EXPECT_EQ(c.joint_position, ref.commanded_joint_position);
      }
      EXPECT_FALSE(c.has_torque || c.has_wrench);
    }
    // COMMANDING_WAIT: the ipo position, plus the mode's field (zero) for the consistency check
    c = reply(SessionState::CommandingWait, m);
    EXPECT_TRUE(c.has_joint_position);
    EXPECT_EQ(c.joint_position, ref.ipo_joint_position);
    EXPECT_EQ(c.has_torque, m == ClientCommandMode::Torque);
    EXPECT_EQ(c.joint_torque, JointArray{});
    EXPECT_EQ(c.has_wrench, m == ClientCommandMode::Wrench);
    EXPECT_EQ(c.wrench, Wrench{});
    // COMMANDING_ACTIVE without a command: a hold at the ipo position, no torque
    c = reply(SessionState::CommandingActive, m);
    EXPECT_TRUE(c.has_joint_position);
    EXPECT_EQ(c.joint_position, ref.ipo_joint_position);
    EXPECT_FALSE(c.has_torque || c.has_wrench);
  }
}

TEST_P(ClientFixture, CommandsWhatTheCommandModeAsks) {
  const JointArray q = fri_test::sample_monitoring().ipo_joint_position, tau{};
  std::uint32_t seq = 1;
  std::vector<ClientCommandMode> modes{ClientCommandMode::NoCommandMode, ClientCommandMode::JointPosition,
                                       ClientCommandMode::Wrench, ClientCommandMode::Torque};
  if (v != Version::V1_15) modes.push_back(ClientCommandMode::CartesianPose);
  for (ClientCommandMode m : modes) {
    SCOPED_TRACE(to_string(m));
    ASSERT_EQ(feed(seq, seq * kMs, SessionState::CommandingActive, m), DatagramStatus::Accepted);
    ++seq;
    EXPECT_EQ(cs.command_mode(), m);
    EXPECT_EQ(cs.build_command(q, tau, out, len),
              m == ClientCommandMode::Torque ? BuildStatus::Ok : BuildStatus::WrongCommandMode);
    if (m == ClientCommandMode::Torque) continue;
    EXPECT_EQ(cs.build_position_command(q, out, len),
              m == ClientCommandMode::JointPosition ? BuildStatus::Ok : BuildStatus::WrongCommandMode);
    if (m != ClientCommandMode::JointPosition) continue;
    const CommandData c = answer_decoded();
    EXPECT_TRUE(c.has_joint_position);
    EXPECT_FALSE(c.has_torque);  // positions only
    EXPECT_EQ(c.joint_position, q);
  }
  EXPECT_EQ(cs.counters().commands_built, 1u);
  EXPECT_EQ(cs.counters().position_commands_built, 1u);
}

TEST_P(ClientFixture, IoOutputsGoIntoTheNextAnswerOnly) {
  EXPECT_EQ(cs.set_output(IoValue::boolean("x", IoDirection::Output, true)), IoStatus::NoMessage);
  ASSERT_EQ(feed(1, kMs), DatagramStatus::Accepted);  // the sample's IO: an input boolean, a digital and an analog output
  EXPECT_EQ(cs.set_output(IoValue::boolean("nowhere", IoDirection::Output, true)), IoStatus::UnknownName);
  EXPECT_EQ(cs.set_output(IoValue::boolean("MediaFlange.InputX3Pin1", IoDirection::Output, true)), IoStatus::NotAnOutput);
  EXPECT_EQ(cs.set_output(IoValue::analog_value("Group.Digital", IoDirection::Output, 1.0)), IoStatus::WrongType);
  EXPECT_EQ(cs.set_output(IoValue::analog_value("Group.AnalogOut", IoDirection::Output,
                                                std::numeric_limits<double>::infinity())),
            IoStatus::InvalidValue);
  EXPECT_EQ(cs.set_output(IoValue::analog_value("Group.AnalogOut", IoDirection::Output, 1.0)), IoStatus::Ok);
  EXPECT_EQ(cs.set_output(IoValue::analog_value("Group.AnalogOut", IoDirection::Output, 2.0)), IoStatus::Ok);  // replaces
  EXPECT_EQ(cs.set_output(IoValue::digital_value("Group.Digital", IoDirection::Output, 9)), IoStatus::Ok);
  ASSERT_EQ(cs.build_command(JointArray{}, JointArray{}, out, len), BuildStatus::Ok);
  CommandData c = answer_decoded();
  ASSERT_EQ(c.io.count, 2);
  EXPECT_EQ(c.io.find("Group.AnalogOut")->analog, 2.0);
  EXPECT_EQ(c.io.find("Group.Digital")->digital, 9u);
  ASSERT_EQ(feed(2, 2 * kMs), DatagramStatus::Accepted);
  ASSERT_EQ(cs.build_reply(out, len), BuildStatus::Ok);
  EXPECT_EQ(answer_decoded().io.count, 0);  // sent once
}

TEST_P(ClientFixture, ConnectionLossBlocksCommandsUntilFreshCommandingActive) {
  const JointArray q{}, tau{};
  ASSERT_EQ(feed(1, 0), DatagramStatus::Accepted);
  EXPECT_FALSE(cs.poll_timeout(49 * kMs));
  EXPECT_TRUE(cs.may_command());
  EXPECT_TRUE(cs.poll_timeout(51 * kMs));  // 50 ms default timeout
  EXPECT_TRUE(cs.poll_timeout(52 * kMs));  // stays lost
  EXPECT_EQ(cs.counters().connection_losses, 1u);
  EXPECT_FALSE(cs.connected());
  EXPECT_FALSE(cs.may_command());
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NoMessage);
  EXPECT_EQ(cs.build_reply(out, len), BuildStatus::NoMessage);

  ASSERT_EQ(feed(60, 60 * kMs, SessionState::MonitoringReady), DatagramStatus::Accepted);
  EXPECT_FALSE(cs.poll_timeout(60 * kMs));
  EXPECT_TRUE(cs.connected());
  EXPECT_FALSE(cs.may_command());  // connected again, but not commanding yet
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::NotCommanding);
  EXPECT_EQ(cs.counters().late, 0u);  // a loss is not a late message
  ASSERT_EQ(feed(61, 61 * kMs), DatagramStatus::Accepted);
  EXPECT_TRUE(cs.may_command());
  EXPECT_EQ(cs.build_command(q, tau, out, len), BuildStatus::Ok);

  // The loss is also noticed by the next datagram when nobody polled.
  ASSERT_EQ(feed(62, 200 * kMs, SessionState::MonitoringWait), DatagramStatus::Accepted);
  EXPECT_EQ(cs.counters().connection_losses, 2u);
  EXPECT_FALSE(cs.may_command());
}

TEST_P(ClientFixture, NonFiniteMessagesAreDroppedAndCounted) {
  ASSERT_EQ(feed(1, kMs), DatagramStatus::Accepted);
  MonitoringData m = fri_test::sample_monitoring(2, v);
  m.measured_joint_position[2] = 0.123456789;  // a value whose bytes occur once
  std::vector<std::uint8_t> bytes(kMaxDatagramSize);
  ASSERT_EQ(encode_monitoring(v, m, bytes, len), EncodeStatus::Ok);
  bytes.resize(len);
  std::vector<std::uint8_t> msg = is_framed(v) ? std::vector<std::uint8_t>(bytes.begin() + 4, bytes.end() - 4) : bytes;
  double target = m.measured_joint_position[2], nan = std::numeric_limits<double>::quiet_NaN();
  bool patched = false;
  for (std::size_t i = 0; i + 8 <= msg.size() && !patched; ++i)
    if (std::memcmp(&msg[i], &target, 8) == 0) {
      std::memcpy(&msg[i], &nan, 8);
      patched = true;
    }
  ASSERT_TRUE(patched);
  if (is_framed(v)) {  // a correct frame around the bad value: the NaN itself is the reason
    std::vector<std::uint8_t> f(msg.size() + kFrameOverhead);
    std::copy(msg.begin(), msg.end(), f.begin() + 4);
    ASSERT_TRUE(frame_in_place(f, msg.size()));
    msg = f;
  }
  EXPECT_EQ(cs.on_datagram(msg, robot, 2 * kMs), DatagramStatus::Invalid);
  EXPECT_EQ(cs.last_decode_status(), DecodeStatus::NonFinite);
  EXPECT_EQ(cs.counters().malformed, 1u);
  EXPECT_EQ(cs.counters().malformed_by_reason[static_cast<std::size_t>(DecodeStatus::NonFinite)], 1u);
  EXPECT_EQ(cs.latest().sequence, 1u);
  EXPECT_TRUE(std::isfinite(cs.latest().measured_joint_position[2]));
  // 2 was dropped as invalid, so 3 shows one lost message.
  EXPECT_EQ(feed(3, 3 * kMs), DatagramStatus::Accepted);
  EXPECT_EQ(cs.counters().lost, 1u);
}

TEST_P(ClientFixture, NoHeapAllocation) {
  std::vector<std::vector<std::uint8_t>> msgs;
  for (std::uint32_t s = 1; s <= 200; ++s) msgs.push_back(mon_bytes(v, s));
  const std::vector<std::uint8_t> garbage(50, 0xEE);
  const JointArray q{}, tau{};
  int ok = 0;
  const auto n = testing_support::allocations_during([&] {
    std::int64_t t = 0;
    for (const auto& m : msgs) {
      t += kMs;
      ok += cs.on_datagram(m, robot, t) == DatagramStatus::Accepted;
      ok += cs.on_datagram(garbage, robot, t) == DatagramStatus::Invalid;
      ok += cs.on_datagram(m, other, t) == DatagramStatus::Foreign;
      ok += cs.set_output(IoValue::digital_value("Group.Digital", IoDirection::Output, 3)) == IoStatus::Ok;
      ok += cs.build_command(q, tau, out, len) == BuildStatus::Ok;
      ok += !cs.poll_timeout(t);
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(ok, 6 * 200);
}

// Framing detection: the first datagram that decodes decides between the 2.7 frame and the bare
// message, and the session reports what it found.
TEST(FriClientFraming, DetectsTheFramingFromTheFirstValidDatagram) {
  const Peer robot = peer("192.170.10.2", 30200);
  for (Version configured : kAllVersions)
    for (Version sent : kAllVersions) {
      SCOPED_TRACE(std::string(to_string(configured)) + " configured, " + to_string(sent) + " sent");
      ClientConfig cc;
      cc.version = configured;
      cc.detect_framing = true;
      ClientSession cs(cc);
      EXPECT_FALSE(cs.detection().done);
      EXPECT_EQ(cs.on_datagram(std::vector<std::uint8_t>{0xde, 0xad}, robot, 0), DatagramStatus::Invalid);  // decides nothing
      EXPECT_FALSE(cs.detection().done);
      ASSERT_EQ(cs.on_datagram(mon_bytes(sent, 1), robot, kMs), DatagramStatus::Accepted);
      const FramingDetection& d = cs.detection();
      EXPECT_TRUE(d.done);
      EXPECT_EQ(d.found, is_framed(sent) ? Framing::LengthCrc : Framing::Bare);
      EXPECT_EQ(d.configured, configured);
      // framed -> 2.7; bare -> the configured bare version (2.5 if 2.7 was configured)
      const Version expect = is_framed(sent) ? Version::V2_7 : (is_framed(configured) ? Version::V2_5 : configured);
      EXPECT_EQ(d.version, expect);
      EXPECT_EQ(cs.version(), expect);
      // Decided once: a datagram of the other framing is now malformed.
      const Version other = is_framed(sent) ? Version::V2_5 : Version::V2_7;
      EXPECT_EQ(cs.on_datagram(mon_bytes(other, 2), robot, 2 * kMs), DatagramStatus::Invalid);
      EXPECT_EQ(cs.last_decode_status(), DecodeStatus::WrongFraming);
      // The answer goes out in the detected version.
      std::array<std::uint8_t, kMaxDatagramSize> out{};
      std::size_t len = 0;
      ASSERT_EQ(cs.build_reply(out, len), BuildStatus::Ok);
      CommandData c;
      EXPECT_EQ(decode_command(expect, std::span(out.data(), len), c), DecodeStatus::Ok);
      cs.reset();
      EXPECT_FALSE(cs.detection().done);
      EXPECT_EQ(cs.version(), configured);
    }
  // Without detection a frame of the wrong kind is just malformed.
  ClientSession fixed(config_for(Version::V1_15));
  EXPECT_EQ(fixed.on_datagram(mon_bytes(Version::V2_7, 1), robot, 0), DatagramStatus::Invalid);
  EXPECT_EQ(fixed.last_decode_status(), DecodeStatus::WrongFraming);
  EXPECT_FALSE(fixed.detection().done);
}
