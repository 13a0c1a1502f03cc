// iiwa-bench's main: Google Benchmark's, on the binary's own pages moved onto anonymous memory
// (rt/code_pages.hpp: on this machine kind the page-cache placement of the executable's pages moves
// single routines by up to 2.2x between processes). The program with its ISA paths has that done by its
// start-up (apps/shell/src/isa_dispatch.cpp); a benchmark built once (build-native) does it here.
// `--file-code-pages` keeps the file-backed pages (the comparison that shows the effect); the JSON
// context records which ran (`code_pages`).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <rt/code_pages.hpp>
#include <rt/isa.hpp>

namespace {

// The code pages of a benchmark built once: moved here unless file_pages; what the context says.
std::string move_code_pages_here(bool file_pages) {
  using Kind = rt::CodePagesAtStart::Kind;
  if (file_pages) return summary(rt::CodePagesAtStart{Kind::FileRequested, 0, 0, ""});
  const rt::CodePagesResult r = rt::move_code_to_anonymous_pages();
  if (!r.ok) std::fprintf(stderr, "iiwa-bench: warning: code pages stay file-backed: %s\n", r.detail.c_str());
  return summary(r.ok ? rt::CodePagesAtStart{Kind::Moved, r.bytes, r.mappings, ""}
                      : rt::CodePagesAtStart{Kind::MoveFailed, r.bytes, r.mappings, r.detail.c_str()});
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  bool file_pages = false;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strcmp(argv[i], "--file-code-pages") == 0)
      file_pages = true;
    else
      args.push_back(argv[i]);
  }
  const rt::CodePagesAtStart start = rt::code_pages_at_start();
  const std::string code_pages = start.by_start_up() ? summary(start) : move_code_pages_here(file_pages);
  int n = static_cast<int>(args.size());
  args.push_back(nullptr);
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::AddCustomContext("code_pages", code_pages);
  const rt::IsaInfo isa = rt::isa_info();
  benchmark::AddCustomContext("isa", std::string(isa.path) + " (" + isa.selection + ")");
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
