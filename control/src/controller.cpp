#include "control/controller.hpp"

namespace control {

const char* to_string(TickStatus s) noexcept {
  static constexpr const char* kNames[] = {"ok", "fallback"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

}  // namespace control
