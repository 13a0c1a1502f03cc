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

}  // namespace rt
