// Encoding and decoding of the FRI datagrams of one version (our nanopb code generated from
// fri/proto/fri_<version>.proto; 2.7 framing in fri/framing.hpp). noexcept, no heap, no
// exceptions; the nanopb structs live on the stack of the call (~2.5 KB).
//
// Decode rules, checked in this order (the first failure is returned, `out` is then unspecified):
//   Empty            zero bytes
//   Oversized        more than kMaxDatagramSize (1500) bytes
//   WrongFraming     2.7: fewer than 8 bytes, or a length that does not match but the datagram
//                    starts like a bare message; 1.15 / 2.5: the datagram is a complete 2.7 frame
//   LengthMismatch   2.7: 8 + L differs from the datagram size
//   BadCrc           2.7: the CRC-32 does not match the L message bytes
//   Malformed        nanopb fails to parse the header (other fields skipped by tag)
//   MissingField     the header or one of its three counters absent (required)
//   WrongIdentifier  messageIdentifier is not kLbrMonitoringMessageId / kLbrCommandMessageId
//   Malformed        nanopb fails on the whole message: truncated, bad wire type, bad varint, a
//                    negative enum value (our enums are unsigned in nanopb), ...
//   FieldTooLarge    a string longer than 63 bytes, more than 7 joint values, 6 wrench
//                    elements, 12 / 7 transformation elements, 10 IO values, 5 transformations
//   MissingField     a field KUKA declares required (IO name / type / direction, timestamp sec /
//                    nanosec, transformation name, redundancy strategy / value, sessionState,
//                    quality), or one our sessions need: monitoring connectionInfo.sendPeriod,
//                    monitorData.measuredJointPosition / measuredTorque; command jointTorque
//                    without jointPosition (the robot checks the position in torque mode too)
//   WrongJointCount  a JointValues with other than 7 values, driveState neither absent nor 7,
//                    robotInfo.numberOfJoints != 7
//   WrongElementCount a wrench not of 6 elements, a transformation not of 12 (1.x) / 7 (2.x)
//   BadEnum          any enum outside its set (session state, quality, client command mode of
//                    the version, safety / drive state, operation / control mode, overlay, IO
//                    type / direction, redundancy strategy)
//   BadIoValue       an IO value whose value field does not match its type, or a boolean not 0/1
//   NonFinite        a NaN or Inf in any double of the message
// Fields of the layout we do not carry (fri/messages.hpp) are decoded and checked as above, then
// dropped; unknown tags are skipped (protobuf rule).
// Encode writes exactly the fields present in the struct (2.7: framed); it refuses non-finite
// values (NonFinite), enum values outside the set, inconsistent IO values and fields the
// version's layout does not have (InvalidField), a message longer than the datagram limit
// (TooLarge) and a too small buffer (BufferTooSmall; a kMaxDatagramSize buffer always suffices).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fri/messages.hpp"
#include "fri/version.hpp"

namespace fri {

enum class DecodeStatus : std::uint8_t {
  Ok,
  Empty,
  Oversized,
  Malformed,
  WrongIdentifier,
  MissingField,
  WrongJointCount,
  NonFinite,
  BadEnum,
  FieldTooLarge,
  WrongElementCount,
  BadIoValue,
  WrongFraming,
  LengthMismatch,
  BadCrc,
};
inline constexpr std::size_t kNumDecodeStatus = 15;
const char* to_string(DecodeStatus s) noexcept;

enum class EncodeStatus : std::uint8_t { Ok, BufferTooSmall, NonFinite, Failed, TooLarge, InvalidField };
const char* to_string(EncodeStatus s) noexcept;

EncodeStatus encode_monitoring(Version v, const MonitoringData& in, std::span<std::uint8_t> out,
                               std::size_t& len) noexcept;
DecodeStatus decode_monitoring(Version v, std::span<const std::uint8_t> in, MonitoringData& out) noexcept;

EncodeStatus encode_command(Version v, const CommandData& in, std::span<std::uint8_t> out, std::size_t& len) noexcept;
DecodeStatus decode_command(Version v, std::span<const std::uint8_t> in, CommandData& out) noexcept;

}  // namespace fri
