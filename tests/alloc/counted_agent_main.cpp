// Test only: mapless-agent with the allocations of all its threads counted from decision
// MAPLESS_ALLOC_WARMUP (default 200) to the last one, by whose code asked (ours or Fast DDS's),
// printed at exit. Every thread: decisions are taken on Fast DDS's receive threads.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "counting_allocator.hpp"
#include "mapless/dds/agent_main.hpp"

int main(int argc, char** argv) {
  const char* w = std::getenv("MAPLESS_ALLOC_WARMUP");
  const std::uint64_t warmup = w ? std::strtoull(w, nullptr, 10) : 200;
  std::uint64_t last = 0;
  mapless::test::AllocationCounts at_last;
  const int rc = mapless::dds::agent_main(argc, argv, [&](std::uint64_t decisions) {
    if (decisions == warmup) mapless::test::start_counting_allocations_everywhere();
    last = decisions;
    at_last = mapless::test::counted_allocations_everywhere();
  });
  mapless::test::stop_counting_allocations_everywhere();
  if (last > warmup) {
    const double n = static_cast<double>(last - warmup);
    std::fprintf(stderr,
                 "agent process: %llu decisions after the first %llu: %llu own allocations, %llu in Fast DDS "
                 "(%.2f per decision, its receive and send paths), %llu in other libraries\n",
                 static_cast<unsigned long long>(last - warmup), static_cast<unsigned long long>(warmup),
                 static_cast<unsigned long long>(at_last.own), static_cast<unsigned long long>(at_last.middleware),
                 static_cast<double>(at_last.middleware) / n, static_cast<unsigned long long>(at_last.other));
  } else {
    std::fprintf(stderr, "agent process: only %llu decisions, none counted (warm-up %llu)\n",
                 static_cast<unsigned long long>(last), static_cast<unsigned long long>(warmup));
  }
  return rc;
}
