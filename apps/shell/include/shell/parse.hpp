// The one parser of numbers and of network addresses on the programs' command lines (option values
// that CLI11 does not check itself: fault specs, IO values, IPV4:PORT). Whole-string: trailing text,
// an empty string, a non-finite or out-of-range value is refused.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace shell {

bool parse_number(std::string_view text, double& out) noexcept;         // finite
bool parse_integer(std::string_view text, long long& out) noexcept;     // decimal
bool parse_unsigned(std::string_view text, std::uint64_t& out) noexcept;
// "IPV4:PORT" (e.g. 127.0.0.1:30200), PORT 1..65535; false + why (naming what is wrong).
bool parse_ipv4_endpoint(const std::string& text, std::string& host, std::uint16_t& port, std::string& why);

}  // namespace shell
