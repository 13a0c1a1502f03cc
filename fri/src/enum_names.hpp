// The lookups behind every to_string (and parse) of the fri enums: the names in a table in
// enumerator order (enumerators 0..N-1), "?" for a value outside it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <string_view>

namespace fri::detail {

template <class E, std::size_t N>
constexpr const char* enum_name(E e, const char* const (&names)[N]) noexcept {
  const auto i = static_cast<std::size_t>(e);
  return i < N ? names[i] : "?";
}

// The enumerator named `text` exactly; false (out unchanged) for any other text.
template <class E, std::size_t N>
bool enum_from_name(std::string_view text, const char* const (&names)[N], E& out) noexcept {
  const auto* found = std::find(std::begin(names), std::end(names), text);
  if (found == std::end(names)) return false;
  out = static_cast<E>(found - std::begin(names));
  return true;
}

}  // namespace fri::detail
