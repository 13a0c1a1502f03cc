// The FRI codec: round trips, every failure class of decode_monitoring / decode_command, the wire
// layout against an independent writer (wire.hpp) and protoc, and no heap use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "fixtures.hpp"
#include "fri/codec.hpp"
#include "run_command.hpp"
#include "wire.hpp"

using namespace fri;
using fri_test::CmdSpec;
using fri_test::MonSpec;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::uint8_t> encode(const MonitoringData& m) {
  std::vector<std::uint8_t> buf(kMaxMonitoringMessageSize);
  std::size_t len = 0;
  EXPECT_EQ(encode_monitoring(m, buf, len), EncodeStatus::Ok);
  buf.resize(len);
  return buf;
}

std::vector<std::uint8_t> encode(const CommandData& c) {
  std::vector<std::uint8_t> buf(kMaxCommandMessageSize);
  std::size_t len = 0;
  EXPECT_EQ(encode_command(c, buf, len), EncodeStatus::Ok);
  buf.resize(len);
  return buf;
}

DecodeStatus dec_mon(const std::vector<std::uint8_t>& b) {
  MonitoringData m;
  return decode_monitoring(b, m);
}
DecodeStatus dec_cmd(const std::vector<std::uint8_t>& b) {
  CommandData c;
  return decode_command(b, c);
}

void expect_equal(const MonitoringData& a, const MonitoringData& b) {
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.reflected_sequence, b.reflected_sequence);
  EXPECT_EQ(a.session_state, b.session_state);
  EXPECT_EQ(a.quality, b.quality);
  EXPECT_EQ(a.send_period_ms, b.send_period_ms);
  EXPECT_EQ(a.receive_multiplier, b.receive_multiplier);
  EXPECT_EQ(a.measured_joint_position, b.measured_joint_position);
  EXPECT_EQ(a.measured_torque, b.measured_torque);
  EXPECT_EQ(a.has_commanded_torque, b.has_commanded_torque);
  EXPECT_EQ(a.commanded_torque, b.commanded_torque);
  EXPECT_EQ(a.has_external_torque, b.has_external_torque);
  EXPECT_EQ(a.external_torque, b.external_torque);
  EXPECT_EQ(a.has_ipo_joint_position, b.has_ipo_joint_position);
  EXPECT_EQ(a.ipo_joint_position, b.ipo_joint_position);
  EXPECT_EQ(a.client_command_mode, b.client_command_mode);
  EXPECT_EQ(a.has_timestamp, b.has_timestamp);
  EXPECT_EQ(a.timestamp_sec, b.timestamp_sec);
  EXPECT_EQ(a.timestamp_nanosec, b.timestamp_nanosec);
}

// Offsets where a top-level field of a protobuf message ends (the only prefixes that can be a
// complete message). Parses keys, varints, fixed64 and length-delimited fields.
std::vector<std::size_t> top_level_ends(const std::vector<std::uint8_t>& b) {
  std::vector<std::size_t> ends;
  std::size_t i = 0;
  auto varint = [&] {
    std::uint64_t v = 0;
    for (int s = 0; i < b.size(); s += 7) {
      const std::uint8_t x = b[i++];
      v |= std::uint64_t(x & 0x7f) << s;
      if (!(x & 0x80)) break;
    }
    return v;
  };
  while (i < b.size()) {
    const std::uint64_t key = varint();
    switch (key & 7) {
      case 0: varint(); break;
      case 1: i += 8; break;
      case 2: i += varint(); break;
      default: ADD_FAILURE() << "unexpected wire type"; return ends;
    }
    ends.push_back(i);
  }
  return ends;
}

// Replace the first occurrence of the 8 bytes of `value` in b with the bytes of `with`.
bool patch_double(std::vector<std::uint8_t>& b, double value, double with) {
  std::uint8_t v[8], w[8];
  std::memcpy(v, &value, 8);
  std::memcpy(w, &with, 8);
  for (std::size_t i = 0; i + 8 <= b.size(); ++i)
    if (std::memcmp(&b[i], v, 8) == 0) {
      std::memcpy(&b[i], w, 8);
      return true;
    }
  return false;
}

}  // namespace

// ---- round trips ----------------------------------------------------------------------------
TEST(FriCodec, MonitoringRoundTripAllFields) {
  const MonitoringData in = fri_test::sample_monitoring();
  const auto bytes = encode(in);
  EXPECT_LE(bytes.size(), kMaxMonitoringMessageSize);
  MonitoringData out;
  ASSERT_EQ(decode_monitoring(bytes, out), DecodeStatus::Ok);
  expect_equal(in, out);
}

TEST(FriCodec, MonitoringRoundTripRequiredFieldsOnly) {
  MonitoringData in = fri_test::sample_monitoring(7);
  in.has_commanded_torque = in.has_external_torque = in.has_ipo_joint_position = in.has_timestamp = false;
  in.commanded_torque = in.external_torque = in.ipo_joint_position = {};
  in.timestamp_sec = in.timestamp_nanosec = 0;
  in.session_state = SessionState::MonitoringWait;
  in.quality = Quality::Poor;
  in.client_command_mode = ClientCommandMode::NoCommandMode;
  MonitoringData out;
  ASSERT_EQ(decode_monitoring(encode(in), out), DecodeStatus::Ok);
  expect_equal(in, out);
}

TEST(FriCodec, MonitoringRoundTripEveryEnumValue) {
  for (int s = 0; s <= kMaxSessionState; ++s)
    for (int q = 0; q <= kMaxQuality; ++q)
      for (int c = 0; c <= kMaxClientCommandMode; ++c) {
        MonitoringData in = fri_test::sample_monitoring();
        in.session_state = static_cast<SessionState>(s);
        in.quality = static_cast<Quality>(q);
        in.client_command_mode = static_cast<ClientCommandMode>(c);
        in.sequence = 0xFFFFFFFFu;  // largest counter
        MonitoringData out;
        ASSERT_EQ(decode_monitoring(encode(in), out), DecodeStatus::Ok);
        expect_equal(in, out);
      }
}

TEST(FriCodec, CommandRoundTrips) {
  const CommandData torque = fri_test::sample_command();
  CommandData out;
  ASSERT_EQ(decode_command(encode(torque), out), DecodeStatus::Ok);
  EXPECT_EQ(out.sequence, torque.sequence);
  EXPECT_EQ(out.reflected_sequence, torque.reflected_sequence);
  EXPECT_TRUE(out.has_joint_position && out.has_torque);
  EXPECT_EQ(out.joint_position, torque.joint_position);
  EXPECT_EQ(out.joint_torque, torque.joint_torque);

  CommandData position_only = torque;
  position_only.has_torque = false;
  ASSERT_EQ(decode_command(encode(position_only), out), DecodeStatus::Ok);
  EXPECT_TRUE(out.has_joint_position);
  EXPECT_FALSE(out.has_torque);
  EXPECT_EQ(out.joint_position, torque.joint_position);

  CommandData header_only;
  header_only.sequence = 3;
  header_only.reflected_sequence = 2;
  ASSERT_EQ(decode_command(encode(header_only), out), DecodeStatus::Ok);
  EXPECT_FALSE(out.has_joint_position || out.has_torque);
  EXPECT_EQ(out.sequence, 3u);
  EXPECT_EQ(out.reflected_sequence, 2u);
}

TEST(FriCodec, EncodeBufferTooSmallAndNonFinite) {
  const MonitoringData m = fri_test::sample_monitoring();
  const auto bytes = encode(m);
  std::vector<std::uint8_t> buf(bytes.size());
  std::size_t len = 0;
  EXPECT_EQ(encode_monitoring(m, buf, len), EncodeStatus::Ok);  // exactly enough
  EXPECT_EQ(len, bytes.size());
  buf.resize(bytes.size() - 1);
  EXPECT_EQ(encode_monitoring(m, buf, len), EncodeStatus::BufferTooSmall);
  EXPECT_EQ(len, 0u);

  MonitoringData bad = m;
  bad.measured_torque[2] = kNaN;
  buf.resize(kMaxMonitoringMessageSize);
  EXPECT_EQ(encode_monitoring(bad, buf, len), EncodeStatus::NonFinite);
  CommandData c = fri_test::sample_command();
  c.joint_torque[6] = -kInf;
  EXPECT_EQ(encode_command(c, buf, len), EncodeStatus::NonFinite);
  c.has_torque = false;  // the bad value is not sent
  EXPECT_EQ(encode_command(c, buf, len), EncodeStatus::Ok);
}

// ---- the wire layout --------------------------------------------------------------------------
TEST(FriCodec, IndependentWireWriterDecodes) {
  MonitoringData m;
  ASSERT_EQ(decode_monitoring(fri_test::monitoring(MonSpec{}).b, m), DecodeStatus::Ok);
  EXPECT_EQ(m.sequence, 5u);
  EXPECT_EQ(m.reflected_sequence, 3u);
  EXPECT_EQ(m.session_state, SessionState::CommandingActive);
  EXPECT_EQ(m.quality, Quality::Excellent);
  EXPECT_EQ(m.client_command_mode, ClientCommandMode::Torque);
  EXPECT_DOUBLE_EQ(m.measured_joint_position[6], 0.1 + 0.6);
  EXPECT_DOUBLE_EQ(m.measured_torque[1], 1.1);
  EXPECT_TRUE(m.has_external_torque && m.has_ipo_joint_position && m.has_timestamp);
  EXPECT_FALSE(m.has_commanded_torque);
  EXPECT_EQ(m.timestamp_sec, 12u);
  EXPECT_EQ(m.timestamp_nanosec, 345u);

  CommandData c;
  ASSERT_EQ(decode_command(fri_test::command(CmdSpec{}).b, c), DecodeStatus::Ok);
  EXPECT_EQ(c.sequence, 8u);
  EXPECT_EQ(c.reflected_sequence, 5u);
  EXPECT_DOUBLE_EQ(c.joint_torque[0], 2.0);
}

TEST(FriCodec, UnknownFieldsAreSkipped) {
  MonSpec s;
  s.with_unknown_field = true;
  EXPECT_EQ(dec_mon(fri_test::monitoring(s).b), DecodeStatus::Ok);
}

TEST(FriCodec, ProtocReadsOurBytesWithThePublicNames) {
  const auto dir = testing_support::fresh_dir("fri-protoc");
  const auto file = dir / "mon.bin";
  const auto bytes = encode(fri_test::sample_monitoring());
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
  const auto r = testing_support::run_command(std::string(PROTOC_EXE) + " -I " + FRI_PROTO_DIR +
                                              " --decode=FRIMonitoringMessage fri_messages.proto < " +
                                              file.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("messageIdentifier: 2380098"), std::string::npos) << r.output;  // 0x245142
  EXPECT_NE(r.output.find("sequenceCounter: 41"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sessionState: COMMANDING_ACTIVE"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("clientCommandMode: TORQUE"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

// ---- failures -------------------------------------------------------------------------------
TEST(FriCodec, EmptyAndOversized) {
  EXPECT_EQ(dec_mon({}), DecodeStatus::Empty);
  EXPECT_EQ(dec_cmd({}), DecodeStatus::Empty);
  auto mon = encode(fri_test::sample_monitoring());
  mon.resize(kMaxMonitoringMessageSize + 1, 0);
  EXPECT_EQ(dec_mon(mon), DecodeStatus::Oversized);
  auto cmd = encode(fri_test::sample_command());
  cmd.resize(kMaxCommandMessageSize + 1, 0);
  EXPECT_EQ(dec_cmd(cmd), DecodeStatus::Oversized);
  // At the limit the length alone is no reason to refuse (zero padding = invalid tag 0).
  mon.resize(kMaxMonitoringMessageSize);
  EXPECT_EQ(dec_mon(mon), DecodeStatus::Malformed);
}

TEST(FriCodec, EveryTruncationIsRejected) {
  const auto mon = encode(fri_test::sample_monitoring());
  const auto ends = top_level_ends(mon);
  ASSERT_EQ(ends.back(), mon.size());
  for (std::size_t n = 1; n < mon.size(); ++n) {
    MonitoringData out;
    const std::vector<std::uint8_t> prefix(mon.begin(), mon.begin() + static_cast<long>(n));
    const DecodeStatus s = decode_monitoring(prefix, out);
    const bool boundary = std::find(ends.begin(), ends.end(), n) != ends.end();
    if (!boundary) {
      EXPECT_EQ(s, DecodeStatus::Malformed) << "prefix " << n;
    } else if (s == DecodeStatus::Ok) {  // a complete message without the trailing optional fields
      EXPECT_FALSE(out.has_ipo_joint_position) << "prefix " << n;
      EXPECT_EQ(out.measured_joint_position, fri_test::sample_monitoring().measured_joint_position);
    } else {
      EXPECT_EQ(s, DecodeStatus::MissingField) << "prefix " << n;
    }
  }
  const auto cmd = encode(fri_test::sample_command());
  const auto cmd_ends = top_level_ends(cmd);
  for (std::size_t n = 1; n < cmd.size(); ++n) {
    const std::vector<std::uint8_t> prefix(cmd.begin(), cmd.begin() + static_cast<long>(n));
    const DecodeStatus s = dec_cmd(prefix);
    if (std::find(cmd_ends.begin(), cmd_ends.end(), n) == cmd_ends.end()) {
      EXPECT_EQ(s, DecodeStatus::Malformed) << "prefix " << n;
    } else {  // only the header: a valid keep-alive answer
      EXPECT_EQ(s, DecodeStatus::Ok) << "prefix " << n;
    }
  }
}

TEST(FriCodec, GarbageIsMalformed) {
  EXPECT_EQ(dec_mon({0xff, 0xff, 0xff}), DecodeStatus::Malformed);
  EXPECT_EQ(dec_mon({0x0a, 0x7f, 0x01}), DecodeStatus::Malformed);  // length beyond the end
  EXPECT_EQ(dec_cmd({0x0b}), DecodeStatus::Malformed);              // wire type 3 (groups)
  EXPECT_EQ(dec_cmd({0x08}), DecodeStatus::Malformed);              // varint missing
}

TEST(FriCodec, WrongIdentifier) {
  EXPECT_EQ(dec_cmd(encode(fri_test::sample_monitoring())), DecodeStatus::WrongIdentifier);
  EXPECT_EQ(dec_mon(encode(fri_test::sample_command())), DecodeStatus::WrongIdentifier);
  MonSpec s;
  s.id = 0x245143;
  EXPECT_EQ(dec_mon(fri_test::monitoring(s).b), DecodeStatus::WrongIdentifier);
  CmdSpec c;
  c.id = 0;
  EXPECT_EQ(dec_cmd(fri_test::command(c).b), DecodeStatus::WrongIdentifier);
}

TEST(FriCodec, MissingFields) {
  auto expect_missing = [](MonSpec s, const char* what) {
    EXPECT_EQ(dec_mon(fri_test::monitoring(s).b), DecodeStatus::MissingField) << what;
  };
  MonSpec s;
  s.with_header = false;
  expect_missing(s, "header");
  s = {};
  s.with_connection_info = false;
  expect_missing(s, "connectionInfo");
  s = {};
  s.with_send_period = false;
  expect_missing(s, "sendPeriod");
  s = {};
  s.with_monitor_data = false;
  expect_missing(s, "monitorData");
  s = {};
  s.n_position = -1;
  expect_missing(s, "measuredJointPosition");
  s = {};
  s.n_torque = -1;
  expect_missing(s, "measuredTorque");

  // each header counter on its own
  using namespace fri::tag;
  for (int skip = 1; skip <= 3; ++skip) {
    fri_test::Wire h;
    if (skip != kHdrMessageIdentifier) h.varint(kHdrMessageIdentifier, kLbrMonitoringMessageId);
    if (skip != kHdrSequenceCounter) h.varint(kHdrSequenceCounter, 1);
    if (skip != kHdrReflectedSequenceCounter) h.varint(kHdrReflectedSequenceCounter, 1);
    MonSpec no_header;
    no_header.with_header = false;
    fri_test::Wire m;
    m.sub(kMonHeader, h);
    const auto rest = fri_test::monitoring(no_header).b;
    m.b.insert(m.b.end(), rest.begin(), rest.end());
    EXPECT_EQ(dec_mon(m.b), DecodeStatus::MissingField) << "header field " << skip;
  }

  CmdSpec c;
  c.n_position = -1;  // torque without joint position: the robot would refuse it
  EXPECT_EQ(dec_cmd(fri_test::command(c).b), DecodeStatus::MissingField);
  c = {};
  c.with_header = false;
  EXPECT_EQ(dec_cmd(fri_test::command(c).b), DecodeStatus::MissingField);
}

TEST(FriCodec, WrongJointCount) {
  auto mon = [](auto edit) {
    MonSpec s;
    edit(s);
    return dec_mon(fri_test::monitoring(s).b);
  };
  EXPECT_EQ(mon([](MonSpec& s) { s.n_position = 6; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(mon([](MonSpec& s) { s.n_position = 0; }), DecodeStatus::WrongJointCount);  // present, empty
  EXPECT_EQ(mon([](MonSpec& s) { s.n_torque = 3; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(mon([](MonSpec& s) { s.n_ext_torque = 1; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(mon([](MonSpec& s) { s.n_ipo = 5; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(mon([](MonSpec& s) { s.number_of_joints = 6; }), DecodeStatus::WrongJointCount);
  // More than 7 values overflow the static nanopb array: nanopb refuses the message.
  EXPECT_EQ(mon([](MonSpec& s) { s.n_position = 8; }), DecodeStatus::Malformed);

  CmdSpec c;
  c.n_position = 6;
  EXPECT_EQ(dec_cmd(fri_test::command(c).b), DecodeStatus::WrongJointCount);
  c = {};
  c.n_torque = 2;
  EXPECT_EQ(dec_cmd(fri_test::command(c).b), DecodeStatus::WrongJointCount);
  c.n_torque = 8;
  EXPECT_EQ(dec_cmd(fri_test::command(c).b), DecodeStatus::Malformed);
}

TEST(FriCodec, NonFiniteValuesAreRejected) {
  const MonitoringData ref = fri_test::sample_monitoring();
  const double targets[] = {ref.measured_joint_position[3], ref.measured_torque[5], ref.external_torque[6],
                            ref.ipo_joint_position[0], ref.commanded_torque[4]};
  for (double target : targets)
    for (double bad : {kNaN, kInf, -kInf}) {
      auto bytes = encode(ref);
      ASSERT_TRUE(patch_double(bytes, target, bad)) << target;
      EXPECT_EQ(dec_mon(bytes), DecodeStatus::NonFinite) << target << " -> " << bad;
    }
  MonSpec s;
  s.position0 = kNaN;
  EXPECT_EQ(dec_mon(fri_test::monitoring(s).b), DecodeStatus::NonFinite);

  const CommandData c = fri_test::sample_command();
  for (double target : {c.joint_position[2], c.joint_torque[6]})
    for (double bad : {kNaN, kInf, -kInf}) {
      auto bytes = encode(c);
      ASSERT_TRUE(patch_double(bytes, target, bad));
      EXPECT_EQ(dec_cmd(bytes), DecodeStatus::NonFinite);
    }
}

TEST(FriCodec, BadEnums) {
  auto mon = [](auto edit) {
    MonSpec s;
    edit(s);
    return dec_mon(fri_test::monitoring(s).b);
  };
  EXPECT_EQ(mon([](MonSpec& s) { s.session_state = 5; }), DecodeStatus::BadEnum);
  // Our enums have no negative values, so nanopb stores them unsigned: a negative value (a
  // 10-byte varint) does not fit and nanopb refuses the message.
  EXPECT_EQ(mon([](MonSpec& s) { s.session_state = -1; }), DecodeStatus::Malformed);
  EXPECT_EQ(mon([](MonSpec& s) { s.session_state = 1 << 20; }), DecodeStatus::BadEnum);
  EXPECT_EQ(mon([](MonSpec& s) { s.quality = 4; }), DecodeStatus::BadEnum);
  EXPECT_EQ(mon([](MonSpec& s) { s.command_mode = 5; }), DecodeStatus::BadEnum);
  EXPECT_EQ(mon([](MonSpec& s) { s.command_mode = 4; }), DecodeStatus::Ok);
}

TEST(FriCodec, StatusNames) {
  for (std::size_t i = 0; i < kNumDecodeStatus; ++i)
    EXPECT_STRNE(to_string(static_cast<DecodeStatus>(i)), "?");
  EXPECT_STREQ(to_string(DecodeStatus::WrongJointCount), "WrongJointCount");
  EXPECT_STREQ(to_string(SessionState::CommandingActive), "COMMANDING_ACTIVE");
  EXPECT_STREQ(to_string(Quality::Fair), "FAIR");
}

TEST(FriCodec, NoHeapAllocation) {
  const MonitoringData m = fri_test::sample_monitoring();
  const CommandData c = fri_test::sample_command();
  std::array<std::uint8_t, kMaxDatagramSize> buf{};
  std::array<std::uint8_t, kMaxDatagramSize> garbage{};
  garbage.fill(0xA5);
  MonitoringData mo;
  CommandData co;
  std::size_t len = 0;
  int ok = 0;
  const auto n = testing_support::allocations_during([&] {
    for (int i = 0; i < 100; ++i) {
      ok += encode_monitoring(m, buf, len) == EncodeStatus::Ok;
      ok += decode_monitoring(std::span(buf.data(), len), mo) == DecodeStatus::Ok;
      ok += encode_command(c, buf, len) == EncodeStatus::Ok;
      ok += decode_command(std::span(buf.data(), len), co) == DecodeStatus::Ok;
      ok += decode_monitoring(garbage, mo) != DecodeStatus::Ok;
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(ok, 500);
}
