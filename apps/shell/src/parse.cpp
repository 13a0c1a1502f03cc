#include "shell/parse.hpp"

#include <arpa/inet.h>

#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

namespace shell {

bool parse_number(std::string_view text, double& out) noexcept {
  if (text.empty() || text.size() > 64 || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  char buf[65];
  text.copy(buf, text.size());
  buf[text.size()] = '\0';
  char* end = nullptr;
  const double v = std::strtod(buf, &end);
  if (end != buf + text.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

bool parse_integer(std::string_view text, long long& out) noexcept {
  const char* first = text.data() + (!text.empty() && text.front() == '+' ? 1 : 0);
  const auto [p, ec] = std::from_chars(first, text.data() + text.size(), out);
  return !text.empty() && ec == std::errc() && p == text.data() + text.size();
}

bool parse_unsigned(std::string_view text, std::uint64_t& out) noexcept {
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && ec == std::errc() && p == text.data() + text.size();
}

bool parse_ipv4_endpoint(const std::string& text, std::string& host, std::uint16_t& port, std::string& why) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) return why = "expected IPV4:PORT, e.g. 127.0.0.1:30200", false;
  long long p = 0;
  if (!parse_integer(std::string_view(text).substr(colon + 1), p) || p < 1 || p > 65535)
    return why = "the port must be a number in 1..65535", false;
  in_addr a{};
  host = text.substr(0, colon);
  if (::inet_pton(AF_INET, host.c_str(), &a) != 1) return why = "'" + host + "' is not an IPv4 address", false;
  port = static_cast<std::uint16_t>(p);
  return true;
}

}  // namespace shell
