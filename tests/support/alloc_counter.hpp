#pragma once
// Counts calls of the global operator new while enabled, to prove that a code path allocates
// nothing. The replacement operators live in alloc_counter.cpp.
#include <cstddef>

namespace lbmpc::test {

/// Starts counting from zero.
void start_counting_allocations();
/// Stops counting and returns the number of allocations since the start.
std::size_t stop_counting_allocations();

}  // namespace lbmpc::test
