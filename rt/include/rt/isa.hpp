// The instruction-set path this code runs on. A program built with its ISA paths
// (cmake/isa_paths.cmake) carries the whole program twice, compiled -march=x86-64-v4 ("avx512") and
// -march=x86-64-v3 ("avx2"), and apps/shell/src/isa_dispatch.cpp picks one at start-up from what the
// CPU reports (or from --isa). A program built once (a test, a sanitizer build) runs its only path.
#pragma once

namespace rt {

struct IsaInfo {
  const char* path;       // "avx512" | "avx2" | "x86-64-v2" | "x86-64": what this code was compiled for
  const char* selection;  // "auto" (the best path the CPU has), "forced" (--isa), or "single" (built once)
};

IsaInfo isa_info() noexcept;

}  // namespace rt
