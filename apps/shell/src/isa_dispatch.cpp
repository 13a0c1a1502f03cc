// The start of a program that carries its ISA paths (cmake/isa_paths.cmake): `main` chooses the path
// once, from what the CPU reports or from --isa (shell/isa_choice.hpp), runs that path's static
// constructors and calls its main. Compiled for the baseline x86-64 (every CPU runs this file); nothing
// here runs in the loop.
//
//   --isa auto|avx2|avx512   the path (default auto: the best one this CPU has); taken out of argv
//   --file-code-pages        keep the executable's pages file-backed; taken out of argv. Without it the
//                            pages are first moved onto anonymous (huge) pages (rt/code_pages.hpp: the page
//                            cache's placement of them changes the code's speed), before any constructor
//                            or thread of the path runs; a failed move is a warning (the program runs on
//                            the file pages)
//   --version                the program, its version, its paths and the one this CPU gets; exit 0
#include <rt/code_pages.hpp>

#include <cstdio>
#include <cstring>

#include "shell/exit_code.hpp"
#include "shell/isa_choice.hpp"

using InitFn = void (*)(int, char**, char**);
using MainFn = int (*)(int, char**, char**);

// The paths' entry points and constructor lists, renamed by cmake/isa_link.py.
extern "C" {
int iiwa_isa_avx512_main(int, char**, char**);
int iiwa_isa_avx2_main(int, char**, char**);
extern const InitFn __start_iiwa_init_avx512[] __attribute__((weak));
extern const InitFn __stop_iiwa_init_avx512[] __attribute__((weak));
extern const InitFn __start_iiwa_init_avx2[] __attribute__((weak));
extern const InitFn __stop_iiwa_init_avx2[] __attribute__((weak));
// Read by rt::isa_info() (rt/isa.hpp): "auto" or "forced".
const char* iiwa_isa_selection = nullptr;
// Written by rt::move_code_at_start(), read by rt::code_pages_at_start() (rt/code_pages.hpp).
IiwaCodePagesRecord iiwa_code_pages_record = {};
}

namespace {

// What -march=x86-64-v3 and -march=x86-64-v4 let the compiler use (GCC's x86-64 psABI levels).
// __builtin_cpu_supports also checks that the OS saves the AVX / AVX-512 registers (XCR0).
constexpr int kV3Features = 16;
constexpr int kV4Features = kV3Features + 5;
constexpr int kPaths = 2;  // best first

struct PathCode {
  MainFn main;
  const InitFn* init_begin;
  const InitFn* init_end;
};

const char* program_name(const char* argv0) {
  const char* slash = std::strrchr(argv0, '/');
  return slash != nullptr ? slash + 1 : argv0;
}

// Removes argv[at .. at + count) and keeps argv[argc] the terminating null pointer.
void remove_args(int& argc, char** argv, int at, int count) {
  for (int j = at; j + count <= argc; ++j) argv[j] = argv[j + count];
  argc -= count;
}

// Takes "--isa X" / "--isa=X" out of argv; value = X, or nullptr when absent. false: --isa without a value.
bool take_isa_option(int& argc, char** argv, const char*& value) {
  value = nullptr;
  for (int i = 1; i < argc; ++i) {
    int used = 0;
    if (std::strcmp(argv[i], "--isa") == 0) {
      if (i + 1 >= argc) return false;
      value = argv[i + 1];
      used = 2;
    } else if (std::strncmp(argv[i], "--isa=", 6) == 0) {
      value = argv[i] + 6;
      used = 1;
    }
    if (used == 0) continue;
    remove_args(argc, argv, i, used);
    return true;
  }
  return true;
}

bool has_version_option(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--version") == 0) return true;
  return false;
}

// Takes every `flag` out of argv; true when there was one.
bool take_flag(int& argc, char** argv, const char* flag) {
  bool found = false;
  for (int i = 1; i < argc;) {
    if (std::strcmp(argv[i], flag) != 0) {
      ++i;
      continue;
    }
    remove_args(argc, argv, i, 1);
    found = true;
  }
  return found;
}

void print_version(const char* program, const shell::IsaPathSpec* paths, int chosen, const char* selection) {
  std::printf("%s %s (built with GCC %s)\nisa paths:", program, IIWA_VERSION, __VERSION__);
  for (int i = 0; i < kPaths; ++i) std::printf(" %s (-march=%s)", paths[i].name, paths[i].march);
  std::printf("\nisa: %s (%s)\n", paths[chosen].name, selection);
}

}  // namespace

int main(int argc, char** argv, char** envp) {
  __builtin_cpu_init();
  const shell::IsaFeature features[kV4Features] = {
      {"sse3", __builtin_cpu_supports("sse3") != 0},         {"ssse3", __builtin_cpu_supports("ssse3") != 0},
      {"sse4.1", __builtin_cpu_supports("sse4.1") != 0},     {"sse4.2", __builtin_cpu_supports("sse4.2") != 0},
      {"popcnt", __builtin_cpu_supports("popcnt") != 0},     {"cmpxchg16b", __builtin_cpu_supports("cmpxchg16b") != 0},
      {"avx", __builtin_cpu_supports("avx") != 0},           {"avx2", __builtin_cpu_supports("avx2") != 0},
      {"bmi", __builtin_cpu_supports("bmi") != 0},           {"bmi2", __builtin_cpu_supports("bmi2") != 0},
      {"f16c", __builtin_cpu_supports("f16c") != 0},         {"fma", __builtin_cpu_supports("fma") != 0},
      {"lzcnt", __builtin_cpu_supports("lzcnt") != 0},       {"movbe", __builtin_cpu_supports("movbe") != 0},
      {"xsave", __builtin_cpu_supports("xsave") != 0},       {"sahf", true /* every x86-64-v2 CPU; GCC has no test */},
      {"avx512f", __builtin_cpu_supports("avx512f") != 0},   {"avx512bw", __builtin_cpu_supports("avx512bw") != 0},
      {"avx512cd", __builtin_cpu_supports("avx512cd") != 0}, {"avx512dq", __builtin_cpu_supports("avx512dq") != 0},
      {"avx512vl", __builtin_cpu_supports("avx512vl") != 0}};
  const shell::IsaPathSpec paths[kPaths] = {{"avx512", "x86-64-v4", kV4Features}, {"avx2", "x86-64-v3", kV3Features}};
  const PathCode code[kPaths] = {{iiwa_isa_avx512_main, __start_iiwa_init_avx512, __stop_iiwa_init_avx512},
                                 {iiwa_isa_avx2_main, __start_iiwa_init_avx2, __stop_iiwa_init_avx2}};
  const char* program = program_name(argc > 0 ? argv[0] : "program");
  const char* wanted = nullptr;
  if (!take_isa_option(argc, argv, wanted)) {
    std::fprintf(stderr, "%s: --isa needs a value: auto, avx2 or avx512\n", program);
    return shell::code(shell::ExitCode::BadUsage);
  }
  const shell::IsaChoice choice = shell::choose_isa_path(wanted, features, paths, kPaths);
  if (choice.path < 0) {
    std::fprintf(stderr, "%s: %s\n", program, choice.message);
    return choice.exit_code;
  }
  iiwa_isa_selection = wanted == nullptr || std::strcmp(wanted, "auto") == 0 ? "auto" : "forced";
  if (has_version_option(argc, argv)) {
    print_version(program, paths, choice.path, iiwa_isa_selection);
    return shell::code(shell::ExitCode::Ok);
  }
  if (!rt::move_code_at_start(take_flag(argc, argv, "--file-code-pages")))
    std::fprintf(stderr, "%s: warning: code pages stay file-backed: %s\n", program, rt::code_pages_at_start().detail);
  const PathCode& run = code[choice.path];
  for (const InitFn* f = run.init_begin; f != run.init_end; ++f) (*f)(argc, argv, envp);
  return run.main(argc, argv, envp);
}
