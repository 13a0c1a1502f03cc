// FRI version names: the one parser and printer of the option value "1.15|2.5|2.7".
#include "fri/version.hpp"

namespace fri {

bool parse_version(std::string_view text, Version& out) noexcept {
  for (Version v : kAllVersions)
    if (text == to_string(v)) {
      out = v;
      return true;
    }
  return false;
}

const char* to_string(Version v) noexcept {
  switch (v) {
    case Version::V1_15: return "1.15";
    case Version::V2_5: return "2.5";
    case Version::V2_7: return "2.7";
  }
  return "?";
}

}  // namespace fri
