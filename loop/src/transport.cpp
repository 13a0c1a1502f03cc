#include "loop/transport.hpp"

namespace loop {

const char* to_string(RxStatus s) noexcept {
  static constexpr const char* kNames[] = {"fresh", "none", "lost"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

}  // namespace loop
