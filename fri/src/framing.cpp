// The 2.7 frame (length + CRC-32, both little-endian fixed32) and zlib's CRC-32; rules in
// fri/framing.hpp.
#include "fri/framing.hpp"

#include <zlib.h>

#include <algorithm>

#include "enum_names.hpp"

namespace fri {

namespace {
std::uint32_t get_le32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
void put_le32(std::uint32_t v, std::uint8_t* p) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  // zlib takes a uInt length; a datagram is at most 1500 bytes, but stay correct for any span.
  uLong crc = ::crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - done, 1u << 30);
    crc = ::crc32(crc, bytes.data() + done, static_cast<uInt>(n));
    done += n;
  }
  return static_cast<std::uint32_t>(crc);
}

FrameStatus unframe(std::span<const std::uint8_t> d, std::span<const std::uint8_t>& message) noexcept {
  if (d.size() < kFrameOverhead) return FrameStatus::TooShort;
  const std::uint64_t length = get_le32(d.data());
  if (length + kFrameOverhead != d.size()) return FrameStatus::LengthMismatch;
  const std::span<const std::uint8_t> body = d.subspan(4, static_cast<std::size_t>(length));
  if (crc32(body) != get_le32(d.data() + 4 + length)) return FrameStatus::BadCrc;
  message = body;
  return FrameStatus::Ok;
}

bool frame_in_place(std::span<std::uint8_t> buf, std::size_t message_len) noexcept {
  if (buf.size() < message_len + kFrameOverhead || message_len > 0xFFFFFFFFu) return false;
  put_le32(static_cast<std::uint32_t>(message_len), buf.data());
  put_le32(crc32(buf.subspan(4, message_len)), buf.data() + 4 + message_len);
  return true;
}

Framing detect_framing(std::span<const std::uint8_t> d) noexcept {
  std::span<const std::uint8_t> body;
  if (unframe(d, body) == FrameStatus::Ok) return Framing::LengthCrc;
  // A bare FRI message starts with its header: key 0x0a (field 1, length-delimited), then a
  // varint length that ends inside the datagram.
  if (d.size() < 2 || d[0] != 0x0a) return Framing::Unknown;
  std::uint64_t len = 0;
  std::size_t i = 1;
  for (int shift = 0; i < d.size() && shift < 35; shift += 7, ++i) {
    len |= static_cast<std::uint64_t>(d[i] & 0x7f) << shift;
    if (!(d[i] & 0x80)) return len <= d.size() - i - 1 ? Framing::Bare : Framing::Unknown;
  }
  return Framing::Unknown;
}

namespace {
constexpr const char* kFramingNames[] = {"unknown", "bare message (1.x / 2.5)", "length + CRC-32 frame (2.7)"};
}  // namespace

const char* to_string(Framing f) noexcept { return detail::enum_name(f, kFramingNames); }

}  // namespace fri
