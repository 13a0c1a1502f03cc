// The 2.7 datagram frame and the CRC-32 it carries. Layout (KUKA's 2.7 encoders and decoders):
//   bytes 0..3        L, little-endian fixed32: the length of the message that follows
//   bytes 4..4+L-1    the protobuf message
//   bytes 4+L..7+L    CRC-32 of those L bytes (zlib's crc32: reflected 0xEDB88320, init and final
//                     xor 0xFFFFFFFF), little-endian fixed32
// A datagram is exactly 8 + L bytes. 1.x and 2.5 send the bare message.
// noexcept, no heap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace fri {

inline constexpr std::size_t kFrameOverhead = 8;  // length + CRC

// zlib's CRC-32 of the bytes (crc32("123456789") = 0xCBF43926).
std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept;

enum class Framing : std::uint8_t {
  Unknown,    // neither a complete frame nor the start of a bare FRI message
  Bare,       // starts like a bare FRI message (field 1, length-delimited, length within the datagram)
  LengthCrc,  // a complete 2.7 frame: 8 + L bytes with a matching CRC
};
const char* to_string(Framing f) noexcept;

// What a datagram looks like (a complete, CRC-correct frame wins over Bare).
Framing detect_framing(std::span<const std::uint8_t> datagram) noexcept;

enum class FrameStatus : std::uint8_t {
  Ok,
  TooShort,        // fewer than 8 bytes: no room for length and CRC
  LengthMismatch,  // 8 + L differs from the datagram size
  BadCrc,          // the CRC does not match the L message bytes
};
// Checks a 2.7 frame; on Ok `message` is the L bytes inside it.
FrameStatus unframe(std::span<const std::uint8_t> datagram, std::span<const std::uint8_t>& message) noexcept;
// Writes length and CRC around a message already placed at buf[4 .. 4+message_len); false if buf
// is shorter than 8 + message_len.
bool frame_in_place(std::span<std::uint8_t> buf, std::size_t message_len) noexcept;

}  // namespace fri
