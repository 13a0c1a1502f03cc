// can-utils' log format (candump -L / -l, read back by canplayer and log2asc):
//   (1700000000.123456) vcan0 123#DEADBEEF        classic frame, 11-bit id (3 hex digits)
//   (1700000000.123456) vcan0 12345678#00         29-bit id (8 hex digits)
//   (1700000000.123456) vcan0 123##1DEADBEEF      CAN FD: "##", the flags nibble (BRS = 1, ESI = 2), data
//   (1700000000.123456) vcan0 123#R               remote request
//   (1700000000.123456) vcan0 20000040#0000000000000000   error frame: CAN_ERR_FLAG | class, 8 digits
// Timestamp: seconds (10 digits, zero-padded) and microseconds of CLOCK_REALTIME. Data in upper-case hex,
// the frame's length in bytes. Formats into a caller's buffer (no allocation): the log thread calls it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "can/frame.hpp"

namespace can {

inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;  // SocketCAN's CAN_ERR_FLAG in can_id
inline constexpr std::size_t kCandumpLineMax = 256;

// One frame as a trivially copyable record (it goes through the log ring).
struct LoggedFrame {
  Frame frame;
};

// Writes the line (without a newline) into out[cap]; returns its length (0 if cap is too small).
inline std::size_t format_candump(const Frame& f, const char* ifname, char* out, std::size_t cap) noexcept {
  if (cap < kCandumpLineMax) return 0;
  static constexpr char kHex[] = "0123456789ABCDEF";
  const std::int64_t t = f.t_ns < 0 ? 0 : f.t_ns;
  int n = std::snprintf(out, cap, "(%010lld.%06lld) %s ", static_cast<long long>(t / 1'000'000'000),
                        static_cast<long long>((t % 1'000'000'000) / 1000), ifname);
  if (n < 0 || static_cast<std::size_t>(n) >= cap - 140) return 0;
  if (f.error)
    n += std::snprintf(out + n, cap - n, "%08X#", static_cast<unsigned>((f.id & 0x1FFFFFFFu) | kCanErrFlag));
  else if (f.eff)
    n += std::snprintf(out + n, cap - n, "%08X#", static_cast<unsigned>(f.id & 0x1FFFFFFFu));
  else
    n += std::snprintf(out + n, cap - n, "%03X#", static_cast<unsigned>(f.id & 0x7FFu));
  std::size_t p = static_cast<std::size_t>(n);
  const int maxlen = f.fd ? kMaxFdLen : kMaxClassicLen;
  const int len = f.len > maxlen ? maxlen : f.len;
  if (!f.fd && f.rtr) {
    out[p++] = 'R';
    if (len > 0) out[p++] = kHex[len & 0xF];
  } else {
    if (f.fd) {
      out[p++] = '#';
      out[p++] = kHex[f.flags & 0xF];
    }
    for (int i = 0; i < len; ++i) {
      out[p++] = kHex[f.data[i] >> 4];
      out[p++] = kHex[f.data[i] & 0xF];
    }
  }
  out[p] = '\0';
  return p;
}

}  // namespace can
