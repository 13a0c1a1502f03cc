// Encoding and decoding of the FRI datagrams (our nanopb code generated from
// fri/proto/fri_messages.proto). noexcept, no heap, no exceptions; the nanopb structs live on
// the stack of the call (1.7 KB for a monitoring message, 1.1 KB for a command).
//
// Decode rules, checked in this order (the first failure is returned, `out` is then unspecified):
//   Empty            zero bytes
//   Oversized        more than kMaxMonitoringMessageSize / kMaxCommandMessageSize bytes
//   Malformed        nanopb fails to parse the datagram (skipping all but the header)
//   MissingField     header or one of its three counters absent
//   WrongIdentifier  messageIdentifier is not kLbrMonitoringMessageId / kLbrCommandMessageId
//   Malformed        nanopb fails on the whole message: truncated, bad wire type, bad varint,
//                    more than 7 values in a JointValues, string/array overflow, a negative
//                    enum value (our enums are unsigned in nanopb), ...
//   MissingField     monitoring: connectionInfo (sessionState, quality, sendPeriod),
//                    monitorData.measuredJointPosition or monitorData.measuredTorque absent;
//                    command: jointTorque without jointPosition (the robot checks the position
//                    in torque mode too)
//   WrongJointCount  a JointValues we read has not exactly 7 values, or robotInfo.numberOfJoints != 7
//   BadEnum          sessionState, quality or clientCommandMode outside its enum
//   NonFinite        a NaN or Inf in any value copied out
// Encode writes exactly the fields present in the struct; it refuses non-finite values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fri/messages.hpp"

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
};
inline constexpr std::size_t kNumDecodeStatus = 9;
const char* to_string(DecodeStatus s) noexcept;

enum class EncodeStatus : std::uint8_t { Ok, BufferTooSmall, NonFinite, Failed };
const char* to_string(EncodeStatus s) noexcept;

EncodeStatus encode_monitoring(const MonitoringData& in, std::span<std::uint8_t> out, std::size_t& len) noexcept;
DecodeStatus decode_monitoring(std::span<const std::uint8_t> in, MonitoringData& out) noexcept;

EncodeStatus encode_command(const CommandData& in, std::span<std::uint8_t> out, std::size_t& len) noexcept;
DecodeStatus decode_command(std::span<const std::uint8_t> in, CommandData& out) noexcept;

}  // namespace fri
