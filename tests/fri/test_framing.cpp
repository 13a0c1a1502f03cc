// The 2.7 frame and its CRC-32: zlib's known vectors, frame / unframe, every framing failure as
// the codec reports it (counted and dropped by both sessions), and framing detection.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fixtures.hpp"
#include "fri/client_session.hpp"
#include "fri/codec.hpp"
#include "fri/framing.hpp"
#include "fri/robot_session.hpp"
#include "wire.hpp"

using namespace fri;

namespace {
std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

std::vector<std::uint8_t> encode_mon(Version v, std::uint32_t seq = 1) {
  return fri_test::encoded(v, fri_test::sample_monitoring(seq, v));
}
}  // namespace

TEST(FriFraming, Crc32KnownVectors) {
  EXPECT_EQ(crc32(bytes("123456789")), 0xCBF43926u);  // zlib's check value
  EXPECT_EQ(crc32({}), 0u);
  EXPECT_EQ(crc32(bytes("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
  EXPECT_EQ(crc32(std::vector<std::uint8_t>(32, 0)), 0x190A55ADu);
  EXPECT_EQ(crc32(std::vector<std::uint8_t>(32, 0xFF)), 0xFF6CAB0Bu);
}

TEST(FriFraming, FrameAndUnframe) {
  std::vector<std::uint8_t> buf(4 + 9 + 4, 0xEE);
  const auto msg = bytes("123456789");
  std::copy(msg.begin(), msg.end(), buf.begin() + 4);
  ASSERT_TRUE(frame_in_place(buf, msg.size()));
  // L = 9 little-endian, the 9 bytes, CRC 0xCBF43926 little-endian
  const std::vector<std::uint8_t> expected{9, 0, 0, 0, '1', '2', '3', '4', '5', '6', '7', '8', '9', 0x26, 0x39, 0xF4, 0xCB};
  EXPECT_EQ(buf, expected);
  EXPECT_EQ(buf, fri_test::framed(msg));
  std::span<const std::uint8_t> inner;
  ASSERT_EQ(unframe(buf, inner), FrameStatus::Ok);
  EXPECT_EQ(std::vector<std::uint8_t>(inner.begin(), inner.end()), msg);
  std::vector<std::uint8_t> small(msg.size() + 7);
  EXPECT_FALSE(frame_in_place(small, msg.size()));

  std::vector<std::uint8_t> empty_frame{0, 0, 0, 0, 0, 0, 0, 0};  // L = 0, crc32("") = 0
  EXPECT_EQ(unframe(empty_frame, inner), FrameStatus::Ok);
  EXPECT_TRUE(inner.empty());
}

TEST(FriFraming, EveryFramingFailureHasItsReason) {
  const auto good = encode_mon(Version::V2_7);
  MonitoringData m;
  ASSERT_EQ(decode_monitoring(Version::V2_7, good, m), DecodeStatus::Ok);

  for (std::size_t i = 4; i < good.size(); ++i) {  // any bit of message or CRC
    auto bad = good;
    bad[i] ^= 0x10;
    EXPECT_EQ(decode_monitoring(Version::V2_7, bad, m), DecodeStatus::BadCrc) << i;
  }
  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(decode_monitoring(Version::V2_7, longer, m), DecodeStatus::LengthMismatch);
  auto wrong_length = good;
  wrong_length[0] ^= 1;
  EXPECT_EQ(decode_monitoring(Version::V2_7, wrong_length, m), DecodeStatus::LengthMismatch);
  wrong_length = good;
  wrong_length[3] = 0xC0;  // 3.2e9: what a bare message's first bytes look like as a length
  EXPECT_EQ(decode_monitoring(Version::V2_7, wrong_length, m), DecodeStatus::LengthMismatch);
  EXPECT_EQ(decode_monitoring(Version::V2_7, std::vector<std::uint8_t>(good.begin(), good.begin() + 7), m),
            DecodeStatus::WrongFraming);
  // A bare message where a frame is expected, and a frame where a bare message is expected.
  EXPECT_EQ(decode_monitoring(Version::V2_7, encode_mon(Version::V2_5), m), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_monitoring(Version::V2_7, encode_mon(Version::V1_15), m), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_monitoring(Version::V2_5, good, m), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_monitoring(Version::V1_15, good, m), DecodeStatus::WrongFraming);
  // A frame whose inner bytes are not a message is malformed, not a framing error.
  EXPECT_EQ(decode_monitoring(Version::V2_7, fri_test::framed({0xff, 0xff, 0xff}), m), DecodeStatus::Malformed);
}

TEST(FriFraming, DetectFraming) {
  EXPECT_EQ(detect_framing(encode_mon(Version::V2_7)), Framing::LengthCrc);
  EXPECT_EQ(detect_framing(encode_mon(Version::V2_5)), Framing::Bare);
  EXPECT_EQ(detect_framing(encode_mon(Version::V1_15)), Framing::Bare);
  EXPECT_EQ(detect_framing({}), Framing::Unknown);
  EXPECT_EQ(detect_framing(bytes("hello world")), Framing::Unknown);
  EXPECT_EQ(detect_framing(std::vector<std::uint8_t>{0x0a, 0x7f, 1, 2}), Framing::Unknown);  // length beyond the end
  auto bad_crc = encode_mon(Version::V2_7);
  bad_crc.back() ^= 1;
  EXPECT_EQ(detect_framing(bad_crc), Framing::Unknown);
  EXPECT_STREQ(to_string(Framing::LengthCrc), "length + CRC-32 frame (2.7)");
}

// Both sessions count framing failures by reason and drop them.
TEST(FriFraming, SessionsCountAndDropBadFrames) {
  Peer robot, client;
  ASSERT_TRUE(Peer::parse("127.0.0.1", 30200, robot));
  ASSERT_TRUE(Peer::parse("127.0.0.1", 30201, client));
  ClientConfig cc;
  cc.version = Version::V2_7;
  ClientSession cs(cc);
  auto bad_crc = encode_mon(Version::V2_7, 1);
  bad_crc[10] ^= 4;
  EXPECT_EQ(cs.on_datagram(bad_crc, robot, 1), DatagramStatus::Invalid);
  EXPECT_EQ(cs.on_datagram(encode_mon(Version::V2_5, 2), robot, 2), DatagramStatus::Invalid);
  auto cut = encode_mon(Version::V2_7, 3);
  cut.pop_back();
  EXPECT_EQ(cs.on_datagram(cut, robot, 3), DatagramStatus::Invalid);
  EXPECT_EQ(cs.on_datagram(encode_mon(Version::V2_7, 4), robot, 4), DatagramStatus::Accepted);
  const auto& k = cs.counters();
  EXPECT_EQ(k.malformed, 3u);
  EXPECT_EQ(k.malformed_by_reason[static_cast<std::size_t>(DecodeStatus::BadCrc)], 1u);
  EXPECT_EQ(k.malformed_by_reason[static_cast<std::size_t>(DecodeStatus::WrongFraming)], 1u);
  EXPECT_EQ(k.malformed_by_reason[static_cast<std::size_t>(DecodeStatus::LengthMismatch)], 1u);
  EXPECT_EQ(k.accepted, 1u);

  RobotSessionConfig rc;
  rc.version = Version::V2_7;
  RobotSession rs(client, rc);
  rs.start();
  MonitoringData meas = fri_test::sample_monitoring(1, Version::V2_7);
  std::vector<std::uint8_t> out(kMaxDatagramSize);
  std::size_t len = 0;
  ASSERT_EQ(rs.build_monitoring(meas, 0, out, len), EncodeStatus::Ok);
  CommandData c = fri_test::sample_command();
  c.io.count = 0;
  c.reflected_sequence = rs.sequence();
  ASSERT_EQ(encode_command(Version::V2_7, c, out, len), EncodeStatus::Ok);
  std::vector<std::uint8_t> cmd(out.begin(), out.begin() + static_cast<long>(len));
  auto flipped = cmd;
  flipped[len - 1] ^= 0x80;  // the CRC itself
  EXPECT_EQ(rs.on_command(flipped, client, 1), CommandResult::Malformed);
  ASSERT_EQ(encode_command(Version::V2_5, c, out, len), EncodeStatus::Ok);
  EXPECT_EQ(rs.on_command(std::span(out.data(), len), client, 1), CommandResult::Malformed);
  EXPECT_EQ(rs.counters().malformed_by_reason[static_cast<std::size_t>(DecodeStatus::BadCrc)], 1u);
  EXPECT_EQ(rs.counters().malformed_by_reason[static_cast<std::size_t>(DecodeStatus::WrongFraming)], 1u);
  EXPECT_EQ(rs.on_command(cmd, client, 1), CommandResult::Accepted);
}
