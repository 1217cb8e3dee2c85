#pragma once
// Test-only: malloc and its family (which operator new, std containers and Eigen all end in)
// interposed by versions that count, per thread, the allocations made while counting is on. Link
// mapless_alloc_counter into a test executable of its own, never into a sanitizer build.

#include <cstdint>

namespace mapless::test {

/// Starts counting this thread's allocations from zero.
void start_counting_allocations();
/// Stops counting and returns the number of allocations this thread made since the start.
std::uint64_t stop_counting_allocations();

}  // namespace mapless::test
