#include "control/controller.hpp"

namespace control {

const char* to_string(TickStatus s) noexcept {
  switch (s) {
    case TickStatus::Ok: return "ok";
    case TickStatus::Fallback: return "fallback";
  }
  return "unknown";
}

}  // namespace control
