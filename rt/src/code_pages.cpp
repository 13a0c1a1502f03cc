// rt::move_code_to_anonymous_pages (code_pages.hpp): read /proc/self/maps, then for each private
// mapping of the executable map an anonymous region, copy the bytes, give it the original protection
// and mremap it over the original address.
#include "rt/code_pages.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

// Absent (null) in a program built once.
extern "C" IiwaCodePagesRecord iiwa_code_pages_record __attribute__((weak));

namespace rt {

namespace {

struct Mapping {
  unsigned long begin = 0, end = 0;
  int prot = 0;
};

std::string errno_text(const char* step) { return std::string(step) + ": " + std::strerror(errno); }

// Parses one /proc/self/maps line; true for a private mapping of `exe`.
bool exe_mapping(const char* line, const char* exe, Mapping& m) {
  char perm[8] = {};
  unsigned long offset = 0;
  int path_at = 0;
  if (std::sscanf(line, "%lx-%lx %7s %lx %*s %*s %n", &m.begin, &m.end, perm, &offset, &path_at) < 4) return false;
  if (path_at <= 0 || perm[3] != 'p') return false;
  const char* path = line + path_at;
  const std::size_t n = std::strlen(exe);
  if (std::strncmp(path, exe, n) != 0 || (path[n] != '\n' && path[n] != '\0')) return false;
  m.prot = (perm[0] == 'r' ? PROT_READ : 0) | (perm[1] == 'w' ? PROT_WRITE : 0) | (perm[2] == 'x' ? PROT_EXEC : 0);
  return (m.prot & PROT_READ) != 0;
}

constexpr std::size_t kHuge = std::size_t{2} << 20;
std::size_t huge_span(std::size_t len) { return (len + kHuge - 1) / kHuge * kHuge; }

// An anonymous region of len bytes starting on a 2 MiB boundary, asked to be backed by transparent huge
// pages (physically contiguous; mremap later splits the mapping but keeps the pages); the rest of the
// reservation is given back. nullptr on failure.
void* contiguous_region(std::size_t len, std::string& detail) {
  const std::size_t span = huge_span(len);
  void* raw = ::mmap(nullptr, span + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) {
    detail = errno_text("mmap");
    return nullptr;
  }
  const auto base = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (base + kHuge - 1) / kHuge * kHuge;
  if (aligned > base) ::munmap(raw, aligned - base);
  const std::uintptr_t tail = aligned + span, end = base + span + kHuge;
  if (end > tail) ::munmap(reinterpret_cast<void*>(tail), end - tail);
  ::madvise(reinterpret_cast<void*>(aligned), span, MADV_HUGEPAGE);  // a hint: 4 KiB pages without THP
  return reinterpret_cast<void*>(aligned);
}

// The anonymous copy of one mapping, moved over it.
bool move_mapping(const Mapping& m, std::string& detail) {
  const std::size_t len = m.end - m.begin;
  void* copy = contiguous_region(len, detail);
  if (copy == nullptr) return false;
  std::memcpy(copy, reinterpret_cast<const void*>(m.begin), len);
  if (::mprotect(copy, len, m.prot) != 0) {
    detail = errno_text("mprotect");
    ::munmap(copy, huge_span(len));
    return false;
  }
  if (::mremap(copy, len, len, MREMAP_MAYMOVE | MREMAP_FIXED, reinterpret_cast<void*>(m.begin)) == MAP_FAILED) {
    detail = errno_text("mremap");
    ::munmap(copy, huge_span(len));
    return false;
  }
  if (huge_span(len) > len) ::munmap(static_cast<char*>(copy) + len, huge_span(len) - len);  // the unused rest
  return true;
}

}  // namespace

CodePagesResult move_code_to_anonymous_pages() noexcept {
  CodePagesResult r;
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) {
    r.detail = errno_text("readlink /proc/self/exe");
    return r;
  }
  exe[n] = '\0';
  // Read the whole list first: moving a mapping rewrites /proc/self/maps under the reader.
  constexpr int kMaxMappings = 64;
  Mapping maps[kMaxMappings];
  int count = 0;
  std::FILE* f = std::fopen("/proc/self/maps", "r");
  if (f == nullptr) {
    r.detail = errno_text("open /proc/self/maps");
    return r;
  }
  char line[4352];
  while (count < kMaxMappings && std::fgets(line, sizeof line, f) != nullptr)
    if (exe_mapping(line, exe, maps[count])) ++count;
  std::fclose(f);
  if (count == 0) {
    r.detail = std::string("no mapping of ") + exe + " in /proc/self/maps";
    return r;
  }
  for (int i = 0; i < count; ++i) {
    if (!move_mapping(maps[i], r.detail)) return r;
    r.bytes += maps[i].end - maps[i].begin;
    ++r.mappings;
  }
  r.ok = true;
  return r;
}

CodePagesAtStart code_pages_at_start() noexcept {
  using Kind = CodePagesAtStart::Kind;
  if (&iiwa_code_pages_record == nullptr) return {Kind::BuiltOnce, 0, 0, ""};
  const IiwaCodePagesRecord& r = iiwa_code_pages_record;
  if (r.state == 0) return {Kind::FileRequested, 0, 0, ""};
  if (r.state == 1) return {Kind::Moved, r.bytes, r.mappings, ""};
  return {Kind::MoveFailed, r.bytes, r.mappings, r.detail};
}

const char* CodePagesAtStart::state() const noexcept {
  switch (kind) {
    case Kind::Moved: return "anonymous";
    case Kind::FileRequested: return "file (--file-code-pages)";
    case Kind::MoveFailed: return "file (move failed)";
    case Kind::BuiltOnce: break;
  }
  return "file (built once)";
}

std::string summary(const CodePagesAtStart& c) {
  if (c.moved()) return std::string(c.state()) + " (" + std::to_string(c.bytes) + " bytes)";
  return std::string(c.state()) + (c.detail[0] != '\0' ? std::string(": ") + c.detail : "");
}

bool move_code_at_start(bool keep_file_pages) noexcept {
  if (&iiwa_code_pages_record == nullptr) return false;
  IiwaCodePagesRecord& rec = iiwa_code_pages_record;
  rec = {};
  if (keep_file_pages) return true;
  const CodePagesResult r = move_code_to_anonymous_pages();
  rec.state = r.ok ? 1 : 2;
  rec.bytes = r.bytes;
  rec.mappings = r.mappings;
  std::snprintf(rec.detail, sizeof rec.detail, "%s", r.detail.c_str());
  return r.ok;
}

}  // namespace rt
