// Counts the program's calls of the replaceable global operator new (every form), so a real-time
// loop can report how many allocations it made (the report's `allocations`; expected 0). Link
// alloc_count.cpp into the executable. C code calling malloc directly is not counted; the loop's
// code paths are also checked allocation-free by the unit tests, which interpose malloc too.
#pragma once

#include <cstdint>

namespace app {
std::uint64_t operator_new_calls() noexcept;
}
