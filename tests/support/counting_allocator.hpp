#pragma once
// Test-only: malloc and its family (which operator new, std containers and Eigen all end in)
// interposed by versions that count, per thread or in the whole process, the allocations made
// while counting is on, each
// attributed to the code that asked for it: this executable's own, Fast DDS's (libfastrtps,
// libfastcdr), or another library's. Link mapless_alloc_counter into a test executable of its
// own, never into a sanitizer build.

#include <cstdint>

namespace mapless::test {

/// Allocations of one thread, by whose code called the allocator (the first caller outside libc
/// and libstdc++).
struct AllocationCounts {
  std::uint64_t own = 0;         // this executable: mapless code, generated types, Eigen
  std::uint64_t middleware = 0;  // Fast DDS
  std::uint64_t other = 0;       // any other library (Protobuf, ...)
  std::uint64_t total() const { return own + middleware + other; }
};

/// Starts counting this thread's allocations from zero.
void start_counting_allocations();
/// This thread's allocations since the start, counting on.
AllocationCounts counted_allocations();
/// Stops counting and returns this thread's allocations since the start.
AllocationCounts stop_counting_allocations();

/// The same for every thread of the process at once (a thread counting on its own, above, is
/// counted there instead).
void start_counting_allocations_everywhere();
AllocationCounts counted_allocations_everywhere();
AllocationCounts stop_counting_allocations_everywhere();

}  // namespace mapless::test
