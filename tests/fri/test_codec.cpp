// The FRI codec, for each version: round trips with every field set, IO values of each type, every
// failure class of decode_monitoring / decode_command, the wire layout against an independent
// writer (wire.hpp) and protoc with our .proto files, fields we do not carry, and no heap use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "compare.hpp"
#include "fixtures.hpp"
#include "fri/codec.hpp"
#include "run_command.hpp"
#include "wire.hpp"

using namespace fri;
using fri_test::CmdSpec;
using fri_test::MonSpec;
using fri_test::Wire;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::uint8_t> encode(Version v, const MonitoringData& m) { return fri_test::encoded(v, m); }
std::vector<std::uint8_t> encode(Version v, const CommandData& c) { return fri_test::encoded(v, c); }

// "prefix" followed by the digit(s) of i (built without operator+, which trips GCC 12's -Wrestrict).
std::string numbered(const char* prefix, int i) {
  std::string s(prefix);
  s.append(std::to_string(i));
  return s;
}

// The protobuf message inside a datagram (2.7: without the frame).
std::vector<std::uint8_t> message_of(Version v, const std::vector<std::uint8_t>& d) {
  if (!is_framed(v)) return d;
  return std::vector<std::uint8_t>(d.begin() + 4, d.end() - 4);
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

struct Codec : ::testing::TestWithParam<Version> {
  Version v = GetParam();
  DecodeStatus dec_mon(const std::vector<std::uint8_t>& b) const {
    MonitoringData m;
    return decode_monitoring(v, b, m);
  }
  DecodeStatus dec_cmd(const std::vector<std::uint8_t>& b) const {
    CommandData c;
    return decode_command(v, b, c);
  }
  // Hand-built messages in this version's datagram form.
  DecodeStatus mon(const MonSpec& s) const { return dec_mon(fri_test::datagram(v, fri_test::monitoring(s))); }
  DecodeStatus cmd(const CmdSpec& s) const { return dec_cmd(fri_test::datagram(v, fri_test::command(s))); }
  int transformation_size() const { return v == Version::V1_15 ? 12 : 7; }
  // re-frame a (modified) message for 2.7
  std::vector<std::uint8_t> as_datagram(const std::vector<std::uint8_t>& msg) const {
    return is_framed(v) ? fri_test::framed(msg) : msg;
  }
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Versions, Codec, ::testing::ValuesIn(kAllVersions),
                         [](const auto& info) { return fri_test::version_name(info.param); });

// ---- round trips ----------------------------------------------------------------------------
TEST_P(Codec, MonitoringRoundTripEveryField) {
  const MonitoringData in = fri_test::sample_monitoring(41, v);
  EXPECT_EQ(in.has_commanded_joint_position, v == Version::V1_15);
  EXPECT_EQ(in.has_external_force, v == Version::V2_7);
  const auto bytes = encode(v, in);
  EXPECT_LE(bytes.size(), kMaxDatagramSize);
  MonitoringData out;
  ASSERT_EQ(decode_monitoring(v, bytes, out), DecodeStatus::Ok);
  fri_test::expect_equal(in, out);
}

TEST_P(Codec, MonitoringRoundTripRequiredFieldsOnly) {
  MonitoringData in;
  in.sequence = 7;
  in.session_state = SessionState::MonitoringWait;
  in.measured_joint_position = {1, 2, 3, 4, 5, 6, 7};
  MonitoringData out;
  ASSERT_EQ(decode_monitoring(v, encode(v, in), out), DecodeStatus::Ok);
  fri_test::expect_equal(in, out);
}

TEST_P(Codec, MonitoringRoundTripEveryEnumValue) {
  for (int s = 0; s <= kMaxSessionState; ++s)
    for (int q = 0; q <= kMaxQuality; ++q)
      for (int c = 0; c <= max_client_command_mode(v); ++c) {
        MonitoringData in = fri_test::sample_monitoring(0xFFFFFFFFu, v);  // largest counter
        in.session_state = static_cast<SessionState>(s);
        in.quality = static_cast<Quality>(q);
        in.client_command_mode = static_cast<ClientCommandMode>(c);
        in.robot_info.safety_state = static_cast<SafetyState>((s + q) % (kMaxSafetyState + 1));
        in.robot_info.operation_mode = static_cast<OperationMode>((s + c) % (kMaxOperationMode + 1));
        in.robot_info.control_mode = static_cast<ControlMode>((q + c) % (kMaxControlMode + 1));
        in.overlay_type = static_cast<OverlayType>(s % (kMaxOverlayType + 1));
        for (std::size_t j = 0; j < kNumJoints; ++j)
          in.robot_info.drive_state[j] = static_cast<DriveState>((j + s) % (kMaxDriveState + 1));
        MonitoringData out;
        ASSERT_EQ(decode_monitoring(v, encode(v, in), out), DecodeStatus::Ok);
        fri_test::expect_equal(in, out);
      }
}

TEST_P(Codec, CommandRoundTrips) {
  const CommandData every = fri_test::sample_command();
  CommandData out;
  ASSERT_EQ(decode_command(v, encode(v, every), out), DecodeStatus::Ok);
  fri_test::expect_equal(every, out);

  CommandData position_only = every;
  position_only.has_torque = position_only.has_wrench = false;
  position_only.io.count = 0;
  ASSERT_EQ(decode_command(v, encode(v, position_only), out), DecodeStatus::Ok);
  fri_test::expect_equal(position_only, out);

  CommandData header_only;
  header_only.sequence = 3;
  header_only.reflected_sequence = 2;
  ASSERT_EQ(decode_command(v, encode(v, header_only), out), DecodeStatus::Ok);
  fri_test::expect_equal(header_only, out);
}

TEST_P(Codec, IoValuesOfEachType) {
  MonitoringData m = fri_test::sample_monitoring(1, v);
  m.io = IoList{};
  m.io.add(IoValue::boolean("b0", IoDirection::Input, false));
  m.io.add(IoValue::boolean("b1", IoDirection::Output, true));
  m.io.add(IoValue::digital_value("d0", IoDirection::Input, 0));
  m.io.add(IoValue::digital_value("dmax", IoDirection::Output, std::numeric_limits<std::uint64_t>::max()));
  m.io.add(IoValue::analog_value("a", IoDirection::Input, -1e-300));
  m.io.add(IoValue::analog_value(std::string(kMaxNameLength, 'n'), IoDirection::Output, 12345.678));
  MonitoringData out;
  ASSERT_EQ(decode_monitoring(v, encode(v, m), out), DecodeStatus::Ok);
  fri_test::expect_equal(m.io, out.io);
  EXPECT_EQ(out.io.find("dmax")->digital, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(out.io.find(std::string(kMaxNameLength, 'n'))->analog, 12345.678);
  EXPECT_EQ(out.io.find("nope"), nullptr);

  // Ten values (KUKA's maximum) in both directions.
  CommandData c;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(c.io.add(IoValue::digital_value(numbered("o", i), IoDirection::Output, i)));
  EXPECT_FALSE(c.io.add(IoValue::digital_value("eleven", IoDirection::Output, 11)));
  CommandData cout;
  ASSERT_EQ(decode_command(v, encode(v, c), cout), DecodeStatus::Ok);
  fri_test::expect_equal(c.io, cout.io);

  // A value whose value field does not match its type is refused both ways.
  std::vector<std::uint8_t> buf(kMaxDatagramSize);
  std::size_t len = 0;
  for (auto bad : {[] { auto x = IoValue::boolean("x", IoDirection::Input, true); x.digital = 2; return x; }(),
                   [] { auto x = IoValue::analog_value("x", IoDirection::Input, 1); x.has_digital = true; return x; }(),
                   [] { auto x = IoValue::digital_value("x", IoDirection::Input, 1); x.has_digital = false; return x; }()}) {
    MonitoringData mb = m;
    mb.io.values[0] = bad;
    EXPECT_EQ(encode_monitoring(v, mb, buf, len), EncodeStatus::InvalidField);
  }
  auto with_io = [&](Wire io) {
    MonSpec s;
    s.io = {io};
    return mon(s);
  };
  using fri_test::io_value;
  EXPECT_EQ(with_io(io_value("ok", 0, 0, true, 1, false, 0)), DecodeStatus::Ok);
  EXPECT_EQ(with_io(io_value("bool2", 0, 0, true, 2, false, 0)), DecodeStatus::BadIoValue);
  EXPECT_EQ(with_io(io_value("analog-without-value", 2, 0, false, 0, false, 0)), DecodeStatus::BadIoValue);
  EXPECT_EQ(with_io(io_value("analog-with-digital", 2, 0, true, 1, true, 0.5)), DecodeStatus::BadIoValue);
  EXPECT_EQ(with_io(io_value("digital-with-analog", 1, 1, true, 1, true, 0.5)), DecodeStatus::BadIoValue);
  EXPECT_EQ(with_io(io_value("no-direction", 1, -1, true, 1, false, 0)), DecodeStatus::MissingField);
  EXPECT_EQ(with_io(io_value("no-type", -1, 0, true, 1, false, 0)), DecodeStatus::MissingField);
  EXPECT_EQ(with_io(io_value("type3", 3, 0, true, 1, false, 0)), DecodeStatus::BadEnum);
  EXPECT_EQ(with_io(io_value("direction2", 1, 2, true, 1, false, 0)), DecodeStatus::BadEnum);
  EXPECT_EQ(with_io(io_value("nan", 2, 0, false, 0, true, kNaN)), DecodeStatus::NonFinite);
  EXPECT_EQ(with_io(io_value(std::string(kMaxNameLength, 'n'), 1, 0, true, 1, false, 0)), DecodeStatus::Ok);
  EXPECT_EQ(with_io(io_value(std::string(kMaxNameLength + 1, 'n'), 1, 0, true, 1, false, 0)), DecodeStatus::FieldTooLarge);
  Wire nameless;
  nameless.enumv(fri_test::tag::kIoType, 1).enumv(fri_test::tag::kIoDirection, 0)
      .varint(fri_test::tag::kIoDigitalValue, 1);
  EXPECT_EQ(with_io(nameless), DecodeStatus::MissingField);
  MonSpec eleven;
  for (int i = 0; i < 11; ++i) eleven.io.push_back(io_value(numbered("io", i), 1, 0, true, 1, false, 0));
  EXPECT_EQ(mon(eleven), DecodeStatus::FieldTooLarge);
  eleven.io.pop_back();
  EXPECT_EQ(mon(eleven), DecodeStatus::Ok);
}

TEST_P(Codec, FieldsOfOtherVersionsAreRefusedOnEncode) {
  std::vector<std::uint8_t> buf(kMaxDatagramSize);
  std::size_t len = 0;
  MonitoringData m = fri_test::sample_monitoring(1, v);
  m.has_commanded_joint_position = true;
  EXPECT_EQ(encode_monitoring(v, m, buf, len), v == Version::V1_15 ? EncodeStatus::Ok : EncodeStatus::InvalidField);
  m = fri_test::sample_monitoring(1, v);
  m.has_external_force = true;
  EXPECT_EQ(encode_monitoring(v, m, buf, len), v == Version::V2_7 ? EncodeStatus::Ok : EncodeStatus::InvalidField);
  m = fri_test::sample_monitoring(1, v);
  m.client_command_mode = ClientCommandMode::CartesianPose;  // 2.x only
  EXPECT_EQ(encode_monitoring(v, m, buf, len), v == Version::V1_15 ? EncodeStatus::InvalidField : EncodeStatus::Ok);
  m = fri_test::sample_monitoring(1, v);
  m.session_state = static_cast<SessionState>(5);
  EXPECT_EQ(encode_monitoring(v, m, buf, len), EncodeStatus::InvalidField);
  m = fri_test::sample_monitoring(1, v);
  m.robot_info.drive_state_count = 3;  // one per joint or none
  EXPECT_EQ(encode_monitoring(v, m, buf, len), EncodeStatus::InvalidField);
}

TEST_P(Codec, EncodeBufferTooSmallNonFiniteAndTheLargestMessageFits) {
  const MonitoringData m = fri_test::sample_monitoring(41, v);
  const auto bytes = encode(v, m);
  std::vector<std::uint8_t> buf(bytes.size());
  std::size_t len = 0;
  EXPECT_EQ(encode_monitoring(v, m, buf, len), EncodeStatus::Ok);  // exactly enough
  EXPECT_EQ(len, bytes.size());
  buf.resize(bytes.size() - 1);
  EXPECT_EQ(encode_monitoring(v, m, buf, len), EncodeStatus::BufferTooSmall);
  EXPECT_EQ(len, 0u);

  MonitoringData bad = m;
  bad.measured_torque[2] = kNaN;
  buf.resize(kMaxDatagramSize);
  EXPECT_EQ(encode_monitoring(v, bad, buf, len), EncodeStatus::NonFinite);
  CommandData c = fri_test::sample_command();
  c.joint_torque[6] = -kInf;
  EXPECT_EQ(encode_command(v, c, buf, len), EncodeStatus::NonFinite);
  c.has_torque = false;  // the bad value is not sent
  EXPECT_EQ(encode_command(v, c, buf, len), EncodeStatus::Ok);

  // Everything our structs can carry at its largest still fits one KUKA datagram (1500 bytes).
  MonitoringData big = fri_test::sample_monitoring(0xFFFFFFFFu, v);
  big.reflected_sequence = big.timestamp_sec = big.timestamp_nanosec = big.send_period_ms = 0xFFFFFFFFu;
  big.io = IoList{};
  for (int i = 0; i < 10; ++i)
    big.io.add(IoValue::digital_value(std::string(kMaxNameLength - 1, 'a') + char('0' + i), IoDirection::Output,
                                      std::numeric_limits<std::uint64_t>::max()));
  ASSERT_EQ(encode_monitoring(v, big, buf, len), EncodeStatus::Ok);
  EXPECT_LE(len, kMaxDatagramSize);
  CommandData bigc = fri_test::sample_command(0xFFFFFFFFu);
  bigc.io = big.io;
  ASSERT_EQ(encode_command(v, bigc, buf, len), EncodeStatus::Ok);
  EXPECT_LE(len, kMaxDatagramSize);
}

// ---- the wire layout --------------------------------------------------------------------------
TEST_P(Codec, IndependentWireWriterDecodes) {
  MonitoringData m;
  MonSpec spec;
  spec.io = {fri_test::io_value("In", 0, 0, true, 1, false, 0), fri_test::io_value("Aout", 2, 1, false, 0, true, 0.75)};
  ASSERT_EQ(decode_monitoring(v, fri_test::datagram(v, fri_test::monitoring(spec)), m), DecodeStatus::Ok);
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
  EXPECT_TRUE(m.robot_info.has_safety_state && m.robot_info.has_operation_mode && m.robot_info.has_control_mode);
  EXPECT_EQ(m.robot_info.safety_state, SafetyState::NormalOperation);
  EXPECT_EQ(m.robot_info.drive_state_count, kNumJoints);
  EXPECT_EQ(m.robot_info.drive_state[6], DriveState::Active);
  EXPECT_EQ(m.robot_info.operation_mode, OperationMode::AutomaticMode);
  EXPECT_EQ(m.robot_info.control_mode, ControlMode::JointImpedance);
  ASSERT_EQ(m.io.count, 2);
  EXPECT_EQ(m.io.values[0].type, IoType::Boolean);
  EXPECT_EQ(m.io.values[0].digital, 1u);
  EXPECT_EQ(m.io.values[1].direction, IoDirection::Output);
  EXPECT_EQ(m.io.values[1].analog, 0.75);

  CommandData c;
  CmdSpec cs;
  cs.n_wrench = 6;
  cs.io = {fri_test::io_value("Out", 1, 1, true, 77, false, 0)};
  ASSERT_EQ(decode_command(v, fri_test::datagram(v, fri_test::command(cs)), c), DecodeStatus::Ok);
  EXPECT_EQ(c.sequence, 8u);
  EXPECT_EQ(c.reflected_sequence, 5u);
  EXPECT_DOUBLE_EQ(c.joint_torque[0], 2.0);
  EXPECT_TRUE(c.has_wrench);
  EXPECT_EQ(c.wrench[5], 6.0);
  ASSERT_EQ(c.io.count, 1);
  EXPECT_EQ(c.io.values[0].digital, 77u);
}

TEST_P(Codec, UnknownFieldsAreSkipped) {
  MonSpec s;
  s.with_unknown_field = true;
  EXPECT_EQ(mon(s), DecodeStatus::Ok);
}

// A field of another version's layout is an unknown tag here: skipped, never misread.
TEST_P(Codec, OtherVersionsFieldsAreSkippedByTag) {
  using namespace fri_test::tag;
  MonSpec s;
  Wire cjp, force;
  cjp.sub(kMdCommandedJointPosition, fri_test::joints(7, 0.5));  // 1.x tag 3
  Wire f;
  for (int i = 0; i < 6; ++i) f.dbl(kCvElement, 10.0 + i);
  force.sub(kMdExternalForce, f);  // 2.7 tag 6
  s.monitor_extra = {cjp, force};
  MonitoringData m;
  ASSERT_EQ(decode_monitoring(v, fri_test::datagram(v, fri_test::monitoring(s)), m), DecodeStatus::Ok);
  EXPECT_EQ(m.has_commanded_joint_position, v == Version::V1_15);
  if (m.has_commanded_joint_position) {
    EXPECT_EQ(m.commanded_joint_position[1], 0.6);
  }
  EXPECT_EQ(m.has_external_force, v == Version::V2_7);
  if (m.has_external_force) {
    EXPECT_EQ(m.external_force[5], 15.0);
  }
  EXPECT_DOUBLE_EQ(m.measured_joint_position[0], 0.1);  // the neighbours are read as before
  EXPECT_DOUBLE_EQ(m.external_torque[0], -1.0);

  // The 1.x / 2.5 end-of-message block (tag 15) is read in those versions and skipped in 2.7.
  Wire end, checksum;
  checksum.varint(kChecksumCrc32, 1234);
  end.varint(kEndMessageLength, 321).sub(kEndMessageChecksum, checksum);
  Wire with_end = fri_test::monitoring(MonSpec{});
  with_end.sub(kMonEndOfMessageData, end);
  EXPECT_EQ(dec_mon(fri_test::datagram(v, with_end)), DecodeStatus::Ok);
  Wire cmd_end = fri_test::command(CmdSpec{});
  cmd_end.sub(kCmdEndOfMessageData, end);
  EXPECT_EQ(dec_cmd(fri_test::datagram(v, cmd_end)), DecodeStatus::Ok);
}

// Transformations (1.x: name + 12 doubles, 2.x: name + 7 doubles) are decoded and checked, not carried.
TEST_P(Codec, TransformationsAreCheckedAndSkipped) {
  const int n = transformation_size();
  MonSpec s;
  for (int i = 0; i < 5; ++i) s.transformations.push_back(fri_test::transformation(numbered("frame", i), n));
  EXPECT_EQ(mon(s), DecodeStatus::Ok);
  s.transformations.push_back(fri_test::transformation("sixth", n));
  EXPECT_EQ(mon(s), DecodeStatus::FieldTooLarge);  // KUKA: at most 5
  s.transformations = {fri_test::transformation("short", n - 1)};
  EXPECT_EQ(mon(s), DecodeStatus::WrongElementCount);
  s.transformations = {fri_test::transformation("long", n + 1)};
  // 2.x stores 7 elements: 8 overflow the array; 1.x stores 12: 13 overflow too.
  EXPECT_EQ(mon(s), DecodeStatus::FieldTooLarge);
  s.transformations = {fri_test::transformation(std::string(kMaxNameLength + 1, 'n'), n)};
  EXPECT_EQ(mon(s), DecodeStatus::FieldTooLarge);
  s.transformations = {fri_test::transformation("nan", n, kNaN)};
  EXPECT_EQ(mon(s), DecodeStatus::NonFinite);
  Wire nameless;
  for (int i = 0; i < n; ++i) nameless.dbl(fri_test::tag::kTrElements, 1.0);
  s.transformations = {nameless};
  EXPECT_EQ(mon(s), DecodeStatus::MissingField);  // name is required

  CmdSpec c;
  c.transformations = {fri_test::transformation("cmd", n)};
  EXPECT_EQ(cmd(c), DecodeStatus::Ok);
  c.transformations = {fri_test::transformation("cmd", n - 1)};
  EXPECT_EQ(cmd(c), DecodeStatus::WrongElementCount);
}

TEST_P(Codec, ProtocReadsOurBytesWithKukasNames) {
  const std::string pkg = "fri_" + fri_test::version_name(v).substr(1);
  const auto dir = testing_support::fresh_dir("fri-protoc");
  auto decode_with_protoc = [&](const std::vector<std::uint8_t>& datagram, const char* type) {
    const auto file = dir / "msg.bin";
    const auto msg = message_of(v, datagram);
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(msg.data()), static_cast<std::streamsize>(msg.size()));
    return testing_support::run_command(std::string(PROTOC_EXE) + " -I " + FRI_PROTO_DIR + " --decode=" + pkg + "." +
                                        type + " " + pkg + ".proto < " + file.string());
  };
  const auto r = decode_with_protoc(encode(v, fri_test::sample_monitoring(41, v)), "FRIMonitoringMessage");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* s : {"messageIdentifier: 2380098", "sequenceCounter: 41", "sessionState: COMMANDING_ACTIVE",
                        "clientCommandMode: TORQUE", "safetyState: SAFETY_STOP_LEVEL_1", "driveState: TRANSITIONING",
                        "operationMode: TEST_MODE_2", "controlMode: JOINT_IMPEDANCE_CONTROLMODE", "overlayType: JOINT",
                        "name: \"Group.AnalogOut\"", "type: ANALOG", "direction: OUTPUT", "analogValue: -3.25",
                        "digitalValue: 244837814094590"})
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
  EXPECT_EQ(r.output.find("commandedJointPosition") != std::string::npos, v == Version::V1_15) << r.output;
  EXPECT_EQ(r.output.find("externalForce") != std::string::npos, v == Version::V2_7) << r.output;
  EXPECT_EQ(r.output.find("\n15:") != std::string::npos || r.output.find("\n6:") != std::string::npos, false)
      << "unknown fields in our own bytes: " << r.output;

  const auto c = decode_with_protoc(encode(v, fri_test::sample_command()), "FRICommandMessage");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  for (const char* s : {"messageIdentifier: 212993", "cartesianWrenchFeedForward", "writeIORequest", "name: \"Out.Bool\""})
    EXPECT_NE(c.output.find(s), std::string::npos) << s << "\n" << c.output;
  std::filesystem::remove_all(dir);
}

// ---- failures -------------------------------------------------------------------------------
TEST_P(Codec, EmptyAndOversized) {
  EXPECT_EQ(dec_mon({}), DecodeStatus::Empty);
  EXPECT_EQ(dec_cmd({}), DecodeStatus::Empty);
  auto mon_bytes = message_of(v, encode(v, fri_test::sample_monitoring(41, v)));
  mon_bytes.resize(kMaxDatagramSize + 1 - (is_framed(v) ? kFrameOverhead : 0), 0);
  EXPECT_EQ(dec_mon(as_datagram(mon_bytes)), DecodeStatus::Oversized);
  EXPECT_EQ(dec_cmd(as_datagram(mon_bytes)), DecodeStatus::Oversized);
  // At the limit the length alone is no reason to refuse (zero padding = invalid tag 0).
  mon_bytes.resize(kMaxDatagramSize - (is_framed(v) ? kFrameOverhead : 0));
  EXPECT_EQ(dec_mon(as_datagram(mon_bytes)), DecodeStatus::Malformed);
}

TEST_P(Codec, EveryTruncationIsRejected) {
  const auto mon_msg = message_of(v, encode(v, fri_test::sample_monitoring(41, v)));
  const auto ends = top_level_ends(mon_msg);
  ASSERT_EQ(ends.back(), mon_msg.size());
  for (std::size_t n = 1; n < mon_msg.size(); ++n) {
    MonitoringData out;
    const std::vector<std::uint8_t> prefix(mon_msg.begin(), mon_msg.begin() + static_cast<long>(n));
    const DecodeStatus s = decode_monitoring(v, as_datagram(prefix), out);
    const bool boundary = std::find(ends.begin(), ends.end(), n) != ends.end();
    if (!boundary) {
      EXPECT_TRUE(s == DecodeStatus::Malformed || s == DecodeStatus::MissingField) << "prefix " << n << " " << to_string(s);
    } else if (s == DecodeStatus::Ok) {  // a complete message without the trailing optional fields
      EXPECT_FALSE(out.has_ipo_joint_position) << "prefix " << n;
      EXPECT_EQ(out.measured_joint_position, fri_test::sample_monitoring().measured_joint_position);
    } else {
      EXPECT_EQ(s, DecodeStatus::MissingField) << "prefix " << n;
    }
  }
  const auto cmd_msg = message_of(v, encode(v, fri_test::sample_command()));
  const auto cmd_ends = top_level_ends(cmd_msg);
  for (std::size_t n = 1; n < cmd_msg.size(); ++n) {
    const std::vector<std::uint8_t> prefix(cmd_msg.begin(), cmd_msg.begin() + static_cast<long>(n));
    const DecodeStatus s = dec_cmd(as_datagram(prefix));
    if (std::find(cmd_ends.begin(), cmd_ends.end(), n) == cmd_ends.end()) {
      EXPECT_TRUE(s == DecodeStatus::Malformed || s == DecodeStatus::MissingField) << "prefix " << n << " " << to_string(s);
    } else {  // only the header: a valid keep-alive answer
      EXPECT_EQ(s, DecodeStatus::Ok) << "prefix " << n;
    }
  }
  if (is_framed(v)) {  // a cut datagram: the frame's length no longer matches
    const auto d = encode(v, fri_test::sample_monitoring(41, v));
    for (std::size_t n = kFrameOverhead; n < d.size(); ++n)
      EXPECT_EQ(dec_mon(std::vector<std::uint8_t>(d.begin(), d.begin() + static_cast<long>(n))), DecodeStatus::LengthMismatch) << n;
    for (std::size_t n = 1; n < kFrameOverhead; ++n)
      EXPECT_EQ(dec_mon(std::vector<std::uint8_t>(d.begin(), d.begin() + static_cast<long>(n))), DecodeStatus::WrongFraming) << n;
  }
}

TEST_P(Codec, GarbageIsMalformed) {
  EXPECT_EQ(dec_mon(as_datagram({0xff, 0xff, 0xff})), DecodeStatus::Malformed);
  EXPECT_EQ(dec_mon(as_datagram({0x0a, 0x7f, 0x01})), DecodeStatus::Malformed);  // length beyond the end
  EXPECT_EQ(dec_cmd(as_datagram({0x0b})), DecodeStatus::Malformed);              // wire type 3 (groups)
  EXPECT_EQ(dec_cmd(as_datagram({0x08})), DecodeStatus::Malformed);              // varint missing
}

TEST_P(Codec, WrongIdentifier) {
  EXPECT_EQ(dec_cmd(encode(v, fri_test::sample_monitoring(41, v))), DecodeStatus::WrongIdentifier);
  EXPECT_EQ(dec_mon(encode(v, fri_test::sample_command())), DecodeStatus::WrongIdentifier);
  MonSpec s;
  s.id = 0x245143;
  EXPECT_EQ(mon(s), DecodeStatus::WrongIdentifier);
  CmdSpec c;
  c.id = 0;
  EXPECT_EQ(cmd(c), DecodeStatus::WrongIdentifier);
}

TEST_P(Codec, MissingMonitoringFields) {
  auto expect_missing = [&](MonSpec s, const char* what) { EXPECT_EQ(mon(s), DecodeStatus::MissingField) << what; };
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
}

// Each header counter on its own (KUKA: required).
TEST_P(Codec, MissingHeaderCounters) {
  using namespace fri_test::tag;
  for (int skip = 1; skip <= 3; ++skip) {
    Wire h;
    if (skip != kHdrMessageIdentifier) h.varint(kHdrMessageIdentifier, fri_test::kMonitoringMessageId);
    if (skip != kHdrSequenceCounter) h.varint(kHdrSequenceCounter, 1);
    if (skip != kHdrReflectedSequenceCounter) h.varint(kHdrReflectedSequenceCounter, 1);
    MonSpec no_header;
    no_header.with_header = false;
    Wire m;
    m.sub(kMonHeader, h);
    const auto rest = fri_test::monitoring(no_header).b;
    m.b.insert(m.b.end(), rest.begin(), rest.end());
    EXPECT_EQ(dec_mon(fri_test::datagram(v, m)), DecodeStatus::MissingField) << "header field " << skip;
  }
}

// sessionState and quality are required in ConnectionInfo, sec and nanosec in TimeStamp.
TEST_P(Codec, MissingConnectionInfoAndTimestampFields) {
  using namespace fri_test::tag;
  for (int skip : {kCiSessionState, kCiQuality}) {
    MonSpec no_ci;
    no_ci.with_connection_info = false;
    Wire m = fri_test::monitoring(no_ci), ci;
    if (skip != kCiSessionState) ci.enumv(kCiSessionState, 1);
    if (skip != kCiQuality) ci.enumv(kCiQuality, 1);
    ci.varint(kCiSendPeriod, 1);
    m.sub(kMonConnectionInfo, ci);
    EXPECT_EQ(dec_mon(fri_test::datagram(v, m)), DecodeStatus::MissingField) << "connectionInfo field " << skip;
  }
  MonSpec t;
  Wire ts;
  ts.varint(kTsSec, 1);  // no nanosec
  Wire md;
  md.sub(kMdTimestamp, ts);
  t.monitor_extra = {md};
  EXPECT_EQ(mon(t), DecodeStatus::MissingField) << "timestamp nanosec";
}

TEST_P(Codec, MissingCommandFields) {
  CmdSpec c;
  c.n_position = -1;  // torque without joint position: the robot would refuse it
  EXPECT_EQ(cmd(c), DecodeStatus::MissingField);
  c = {};
  c.with_header = false;
  EXPECT_EQ(cmd(c), DecodeStatus::MissingField);
}

TEST_P(Codec, WrongJointAndElementCounts) {
  auto m = [&](auto edit) {
    MonSpec s;
    edit(s);
    return mon(s);
  };
  EXPECT_EQ(m([](MonSpec& s) { s.n_position = 6; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(m([](MonSpec& s) { s.n_position = 0; }), DecodeStatus::WrongJointCount);  // present, empty
  EXPECT_EQ(m([](MonSpec& s) { s.n_torque = 3; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(m([](MonSpec& s) { s.n_ext_torque = 1; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(m([](MonSpec& s) { s.n_ipo = 5; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(m([](MonSpec& s) { s.number_of_joints = 6; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(m([](MonSpec& s) { s.n_drive = 3; }), DecodeStatus::WrongJointCount);
  EXPECT_EQ(m([](MonSpec& s) { s.n_drive = 0; }), DecodeStatus::Ok);  // absent is fine
  // More than 7 values overflow the static nanopb arrays.
  EXPECT_EQ(m([](MonSpec& s) { s.n_position = 8; }), DecodeStatus::FieldTooLarge);
  EXPECT_EQ(m([](MonSpec& s) { s.n_drive = 8; }), DecodeStatus::FieldTooLarge);

  CmdSpec c;
  c.n_position = 6;
  EXPECT_EQ(cmd(c), DecodeStatus::WrongJointCount);
  c = {};
  c.n_torque = 2;
  EXPECT_EQ(cmd(c), DecodeStatus::WrongJointCount);
  c.n_torque = 8;
  EXPECT_EQ(cmd(c), DecodeStatus::FieldTooLarge);
  c = {};
  c.n_wrench = 5;
  EXPECT_EQ(cmd(c), DecodeStatus::WrongElementCount);
  c.n_wrench = 7;
  EXPECT_EQ(cmd(c), DecodeStatus::FieldTooLarge);
}

TEST_P(Codec, NonFiniteValuesAreRejected) {
  const MonitoringData ref = fri_test::sample_monitoring(41, v);
  std::vector<double> targets{ref.measured_joint_position[3], ref.measured_torque[5], ref.external_torque[6],
                              ref.ipo_joint_position[0],      ref.commanded_torque[4], ref.tracking_performance,
                              ref.io.values[2].analog};
  if (ref.has_commanded_joint_position) targets.push_back(ref.commanded_joint_position[2]);
  if (ref.has_external_force) targets.push_back(ref.external_force[1]);
  for (double target : targets)
    for (double bad : {kNaN, kInf, -kInf}) {
      auto msg = message_of(v, encode(v, ref));
      ASSERT_TRUE(patch_double(msg, target, bad)) << target;
      EXPECT_EQ(dec_mon(as_datagram(msg)), DecodeStatus::NonFinite) << target << " -> " << bad;
    }
  MonSpec s;
  s.position0 = kNaN;
  EXPECT_EQ(mon(s), DecodeStatus::NonFinite);

  const CommandData c = fri_test::sample_command();
  for (double target : {c.joint_position[2], c.joint_torque[6], c.wrench[3], c.io.values[2].analog})
    for (double bad : {kNaN, kInf, -kInf}) {
      auto msg = message_of(v, encode(v, c));
      ASSERT_TRUE(patch_double(msg, target, bad));
      EXPECT_EQ(dec_cmd(as_datagram(msg)), DecodeStatus::NonFinite);
    }
}

TEST_P(Codec, BadEnums) {
  auto m = [&](auto edit) {
    MonSpec s;
    edit(s);
    return mon(s);
  };
  EXPECT_EQ(m([](MonSpec& s) { s.session_state = 5; }), DecodeStatus::BadEnum);
  // Our enums have no negative values, so nanopb stores them unsigned: a negative value (a
  // 10-byte varint) does not fit and nanopb refuses the message.
  EXPECT_EQ(m([](MonSpec& s) { s.session_state = -1; }), DecodeStatus::Malformed);
  EXPECT_EQ(m([](MonSpec& s) { s.session_state = 1 << 20; }), DecodeStatus::BadEnum);
  EXPECT_EQ(m([](MonSpec& s) { s.quality = 4; }), DecodeStatus::BadEnum);
  EXPECT_EQ(m([](MonSpec& s) { s.command_mode = 5; }), DecodeStatus::BadEnum);
  // CARTESIAN_POSE (4) exists from 2.x on.
  EXPECT_EQ(m([](MonSpec& s) { s.command_mode = 4; }), v == Version::V1_15 ? DecodeStatus::BadEnum : DecodeStatus::Ok);
  EXPECT_EQ(m([](MonSpec& s) { s.safety_state = 4; }), DecodeStatus::BadEnum);
  EXPECT_EQ(m([](MonSpec& s) { s.drive_state = 3; }), DecodeStatus::BadEnum);
  EXPECT_EQ(m([](MonSpec& s) { s.operation_mode = 3; }), DecodeStatus::BadEnum);
  EXPECT_EQ(m([](MonSpec& s) { s.control_mode = 4; }), DecodeStatus::BadEnum);
  Wire overlay;
  overlay.enumv(fri_test::tag::kIpoOverlayType, 3);
  MonSpec s;
  Wire msg = fri_test::monitoring(s);
  msg.sub(fri_test::tag::kMonIpoData, overlay);  // a second ipoData is merged into the first (protobuf rule)
  EXPECT_EQ(dec_mon(fri_test::datagram(v, msg)), DecodeStatus::BadEnum);
  CmdSpec c;
  c.io = {fri_test::io_value("o", 5, 1, true, 1, false, 0)};
  EXPECT_EQ(cmd(c), DecodeStatus::BadEnum);
}

TEST(FriCodecNames, StatusAndEnumNames) {
  for (std::size_t i = 0; i < kNumDecodeStatus; ++i) EXPECT_STRNE(to_string(static_cast<DecodeStatus>(i)), "?");
  EXPECT_STREQ(to_string(static_cast<DecodeStatus>(kNumDecodeStatus)), "?");
  EXPECT_STREQ(to_string(DecodeStatus::WrongJointCount), "WrongJointCount");
  EXPECT_STREQ(to_string(DecodeStatus::BadCrc), "BadCrc");
  EXPECT_STREQ(to_string(EncodeStatus::TooLarge), "TooLarge");
  EXPECT_STREQ(to_string(SessionState::CommandingActive), "COMMANDING_ACTIVE");
  EXPECT_STREQ(to_string(Quality::Fair), "FAIR");
  EXPECT_STREQ(to_string(SafetyState::SafetyStopLevel0), "SAFETY_STOP_LEVEL_0");
  EXPECT_STREQ(to_string(DriveState::Transitioning), "TRANSITIONING");
  EXPECT_STREQ(to_string(OperationMode::AutomaticMode), "AUTOMATIC_MODE");
  EXPECT_STREQ(to_string(ControlMode::NoControl), "NO_CONTROLMODE");
  EXPECT_STREQ(to_string(OverlayType::Cartesian), "CARTESIAN");
  EXPECT_STREQ(to_string(IoType::Analog), "ANALOG");
  EXPECT_STREQ(to_string(IoDirection::Output), "OUTPUT");
  EXPECT_STREQ(to_string(ClientCommandMode::CartesianPose), "CARTESIAN_POSE");
}

TEST(FriVersion, ParseAndPrintTheOptionValues) {
  Version v = Version::V2_5;
  for (Version w : kAllVersions) {
    ASSERT_TRUE(parse_version(to_string(w), v));
    EXPECT_EQ(v, w);
  }
  EXPECT_STREQ(kVersionChoices, "1.15|2.5|2.7");
  for (const char* bad : {"", "1", "1.x", "2.6", "2.7 ", " 2.7", "v2.7", "1.150"}) {
    v = Version::V2_5;
    EXPECT_FALSE(parse_version(bad, v)) << bad;
    EXPECT_EQ(v, Version::V2_5);  // unchanged
  }
  EXPECT_TRUE(has_commanded_joint_position(Version::V1_15) && !has_commanded_joint_position(Version::V2_5));
  EXPECT_TRUE(has_external_force(Version::V2_7) && !has_external_force(Version::V2_5));
  EXPECT_TRUE(is_framed(Version::V2_7) && !is_framed(Version::V2_5) && !is_framed(Version::V1_15));
}

TEST_P(Codec, NoHeapAllocation) {
  const MonitoringData m = fri_test::sample_monitoring(41, v);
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
      ok += encode_monitoring(v, m, buf, len) == EncodeStatus::Ok;
      ok += decode_monitoring(v, std::span(buf.data(), len), mo) == DecodeStatus::Ok;
      ok += encode_command(v, c, buf, len) == EncodeStatus::Ok;
      ok += decode_command(v, std::span(buf.data(), len), co) == DecodeStatus::Ok;
      ok += decode_monitoring(v, garbage, mo) != DecodeStatus::Ok;
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(ok, 500);
}
