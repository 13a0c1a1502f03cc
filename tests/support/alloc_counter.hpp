// Counts heap allocations made by this process (global operator new and malloc family are
// replaced in alloc_counter.cpp). Link alloc_counter.cpp into a test binary to use it.
#pragma once

#include <cstddef>

namespace testing_support {

// Number of allocations since program start (operator new, malloc, calloc, realloc, aligned).
std::size_t allocation_count() noexcept;

// Allocations made while running f.
template <class F>
std::size_t allocations_during(F&& f) {
  const std::size_t before = allocation_count();
  f();
  return allocation_count() - before;
}

// Counts from construction to stop(), for tests that interleave set-up and measured calls.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()) {}
  long stop() const noexcept { return static_cast<long>(allocation_count() - start_); }

 private:
  std::size_t start_;
};

}  // namespace testing_support
