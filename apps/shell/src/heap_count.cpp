#include "shell/heap_count.hpp"

#include <atomic>
#include <cstddef>

namespace {
std::atomic<std::uint64_t> g_calls{0};
inline void count() noexcept { g_calls.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

namespace shell {
std::uint64_t heap_allocations() noexcept { return g_calls.load(std::memory_order_relaxed); }
}  // namespace shell

// The linker's --wrap=SYMBOL sends every undefined reference to SYMBOL to __wrap_SYMBOL and makes
// __real_SYMBOL the original.
extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);
void* __real_memalign(std::size_t, std::size_t);
void* __real_valloc(std::size_t);
void* __real_pvalloc(std::size_t);

void* __wrap_malloc(std::size_t n) {
  count();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t s) {
  count();
  return __real_calloc(n, s);
}
void* __wrap_realloc(void* p, std::size_t n) {
  count();
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t a, std::size_t n) {
  count();
  return __real_aligned_alloc(a, n);
}
int __wrap_posix_memalign(void** p, std::size_t a, std::size_t n) {
  count();
  return __real_posix_memalign(p, a, n);
}
void* __wrap_memalign(std::size_t a, std::size_t n) {
  count();
  return __real_memalign(a, n);
}
void* __wrap_valloc(std::size_t n) {
  count();
  return __real_valloc(n);
}
void* __wrap_pvalloc(std::size_t n) {
  count();
  return __real_pvalloc(n);
}
}
