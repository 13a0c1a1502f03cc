// Counts the program's heap allocations, so that a real-time loop can report how many it made (the
// reports' `allocations`; expected 0 after warm-up). Every call of malloc, calloc, realloc,
// aligned_alloc, posix_memalign, memalign, valloc and pvalloc from the program's code, the C++ library
// (operator new calls malloc) and the C library's functions outside its allocator itself is counted:
// the link wraps them (--wrap, see apps/shell/CMakeLists.txt: iiwa_heap_count). Calls inside glibc's malloc
// implementation (e.g. its own arenas) are not.
#pragma once

#include <cstdint>

namespace shell {
std::uint64_t heap_allocations() noexcept;
}
