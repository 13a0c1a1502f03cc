// The libFuzzer entry point every target in this folder defines, and how a target says that an input
// broke an invariant: FUZZ_CHECK aborts (libFuzzer and the sanitizers report it with the input).
// The same sources build (a) with clang's -fsanitize=fuzzer,address,undefined into fuzz_<target>
// (`make fuzz`) and (b) with the normal compiler and replay_main.cpp into fuzz_replay_<target>,
// which runs every file of tests/fuzz/corpus/<target>/ in `make test`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

#define FUZZ_CHECK(cond)                                                                  \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "fuzz invariant violated: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)
