#include "rt/isa.hpp"

// Defined by the ISA dispatcher (apps/shell/src/isa_dispatch.cpp) in a program that carries its ISA
// paths; absent (null) in a program built once.
extern "C" const char* iiwa_isa_selection __attribute__((weak));

namespace rt {

IsaInfo isa_info() noexcept {
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  const char* path = "avx512";
#elif defined(__AVX2__) && defined(__FMA__)
  const char* path = "avx2";
#elif defined(__SSE4_2__) && defined(__POPCNT__)
  const char* path = "x86-64-v2";
#else
  const char* path = "x86-64";
#endif
  return {path, &iiwa_isa_selection != nullptr && iiwa_isa_selection != nullptr ? iiwa_isa_selection : "single"};
}

}  // namespace rt
