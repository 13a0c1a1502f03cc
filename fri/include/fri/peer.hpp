// An IPv4 UDP endpoint (sockaddr_in wrapper): equality on address + port, text form for logs.
// No heap: to_string returns a fixed char array.
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstdint>

namespace fri {

struct Peer {
  sockaddr_in addr{};  // AF_INET, network byte order

  // "a.b.c.d" (dotted quad only, no name lookup) and a host-order port; false on a bad address.
  static bool parse(const char* ipv4, std::uint16_t port, Peer& out) noexcept;
  std::uint16_t port() const noexcept;          // host byte order
  std::uint32_t address() const noexcept;       // host byte order
  bool valid() const noexcept { return addr.sin_family == AF_INET; }

  using Text = std::array<char, 24>;            // "255.255.255.255:65535" + NUL
  Text to_string() const noexcept;

  friend bool operator==(const Peer& a, const Peer& b) noexcept {
    return a.addr.sin_family == b.addr.sin_family && a.addr.sin_port == b.addr.sin_port &&
           a.addr.sin_addr.s_addr == b.addr.sin_addr.s_addr;
  }
};

}  // namespace fri
