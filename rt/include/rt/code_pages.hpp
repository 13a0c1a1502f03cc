// Moves the running executable's own file-backed pages (code, read-only data, unwritten data) onto
// anonymous memory, once, at start-up, before any other thread runs.
//
// Why: the page cache decides where an executable's pages lie in physical memory, and on the machines
// this project is measured on (a PVM guest) that placement changes the speed of the code: the same
// bytes ran `aba_derivatives` in 405 or 900 ns depending on which pages the file was read into
// (bench/README.md, "Reading the figures"). The copy is made in transparent huge pages (physically
// contiguous, where the kernel grants them; 4 KiB pages otherwise) and then moved onto the original
// addresses: it runs at the fast figure in every process whatever the page cache holds, and a later
// rebuild or page-cache drop changes nothing in a running process.
#pragma once

#include <cstddef>
#include <string>

// The start-up's record (rt::move_code_at_start writes it, rt::code_pages_at_start reads it), defined by
// the ISA dispatcher (apps/shell/src/isa_dispatch.cpp) outside the paths, so that both paths read one.
struct IiwaCodePagesRecord {
  int state;  // 0 not moved (--file-code-pages), 1 moved, 2 the move failed
  unsigned long bytes;
  int mappings;
  char detail[192];
};

namespace rt {

struct CodePagesResult {
  bool ok = false;
  std::size_t bytes = 0;  // bytes moved
  int mappings = 0;       // mappings moved
  std::string detail;     // on failure: the step and errno text
};

// Replaces every private file mapping of /proc/self/exe with an anonymous copy of the same bytes,
// address and protection (mremap over the original). Single-threaded start-up only: another thread
// writing the executable's data while it is copied would lose the write. On failure the mappings not yet
// moved stay file-backed (the program runs on, as before) and `detail` names the step.
CodePagesResult move_code_to_anonymous_pages() noexcept;

// What the program's start-up did with those pages, for its report. A program that carries its ISA paths
// moves them in `main` (apps/shell/src/isa_dispatch.cpp), before any constructor or thread of its path
// runs, unless started with --file-code-pages; a program built once (a test, a sanitizer build) does not.
struct CodePagesAtStart {
  enum class Kind { Moved, FileRequested, MoveFailed, BuiltOnce };
  Kind kind;
  std::size_t bytes;   // moved
  int mappings;        // moved
  const char* detail;  // the failed step and errno text, else ""
  // "anonymous" | "file (--file-code-pages)" | "file (move failed)" | "file (built once)"
  const char* state() const noexcept;
  bool moved() const noexcept { return kind == Kind::Moved; }
  bool by_start_up() const noexcept { return kind != Kind::BuiltOnce; }  // false: no start-up move
};
CodePagesAtStart code_pages_at_start() noexcept;

// One line for a report: "anonymous (N bytes)" when moved, else the state and the failed step.
std::string summary(const CodePagesAtStart& c);

// The start-up's move (or not, keep_file_pages), recorded for code_pages_at_start(). Only the ISA
// dispatcher calls it, first thing in `main`; false when the move failed (the program runs on file pages).
bool move_code_at_start(bool keep_file_pages) noexcept;

}  // namespace rt
