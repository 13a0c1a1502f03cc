// The choice of a program's ISA path (cmake/isa_paths.cmake) from the CPU's features and --isa: the rule
// the dispatcher (src/isa_dispatch.cpp) applies at start-up, kept apart from the CPU query so that it is
// tested with any feature set. Plain C++ without allocation: compiled for the baseline x86-64.
#pragma once

#include <cstddef>

namespace shell {

struct IsaFeature {
  const char* name;  // as GCC's __builtin_cpu_supports and /proc/cpuinfo spell it (avx512f, fma, ...)
  bool present;
};

struct IsaPathSpec {
  const char* name;   // "avx512", "avx2"
  const char* march;  // the -march its code is compiled with
  int feature_count;  // it needs features[0 .. feature_count)
};

// The result: the path's index, or -1 with exit_code (shell::ExitCode) and the message to print
// ("--isa avx512: this CPU lacks avx512bw (...)").
struct IsaChoice {
  int path = -1;
  int exit_code = 0;
  char message[192] = {};
};

// wanted: nullptr or "auto" (the first path, best first, whose features are all present), or a path's name.
IsaChoice choose_isa_path(const char* wanted, const IsaFeature* features, const IsaPathSpec* paths,
                          int path_count) noexcept;

}  // namespace shell
