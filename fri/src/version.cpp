// FRI version names: the one parser and printer of the option value "1.15|2.5|2.7".
#include "fri/version.hpp"

#include <iterator>

#include "enum_names.hpp"

namespace fri {

namespace {
constexpr const char* kVersionNames[] = {"1.15", "2.5", "2.7"};  // in enumerator order
static_assert(std::size(kVersionNames) == kNumVersions);
}  // namespace

bool parse_version(std::string_view text, Version& out) noexcept {
  return detail::enum_from_name(text, kVersionNames, out);
}

const char* to_string(Version v) noexcept { return detail::enum_name(v, kVersionNames); }

}  // namespace fri
