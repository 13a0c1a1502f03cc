// Peer: parse / print an IPv4 endpoint without heap or name lookup.
#include "fri/peer.hpp"

#include <arpa/inet.h>

#include <cstdio>

namespace fri {

bool Peer::parse(const char* ipv4, std::uint16_t port, Peer& out) noexcept {
  Peer p;
  p.addr.sin_family = AF_INET;
  p.addr.sin_port = htons(port);
  if (ipv4 == nullptr || inet_pton(AF_INET, ipv4, &p.addr.sin_addr) != 1) return false;
  out = p;
  return true;
}

std::uint16_t Peer::port() const noexcept { return ntohs(addr.sin_port); }
std::uint32_t Peer::address() const noexcept { return ntohl(addr.sin_addr.s_addr); }

Peer::Text Peer::to_string() const noexcept {
  Text t{};
  const std::uint32_t a = address();
  std::snprintf(t.data(), t.size(), "%u.%u.%u.%u:%u", (a >> 24) & 255u, (a >> 16) & 255u, (a >> 8) & 255u,
                a & 255u, static_cast<unsigned>(port()));
  return t;
}

}  // namespace fri
