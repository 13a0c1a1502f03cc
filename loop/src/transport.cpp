#include "loop/transport.hpp"

namespace loop {

const char* to_string(RxStatus s) noexcept {
  switch (s) {
    case RxStatus::Fresh: return "fresh";
    case RxStatus::None: return "none";
    case RxStatus::Lost: return "lost";
  }
  return "unknown";
}

}  // namespace loop
