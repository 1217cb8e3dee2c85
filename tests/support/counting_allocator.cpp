#include "counting_allocator.hpp"

#include <dlfcn.h>
#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

// glibc's own allocator, under the names it exports beside malloc.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace mapless::test {
namespace {

// Plain thread-locals of trivial type: no allocation on first use (that would recurse).
thread_local bool counting = false;
thread_local bool inside = false;  // attributing: backtrace and dladdr may allocate themselves
thread_local AllocationCounts counts;
// Counting in every thread of the process, into shared counters.
std::atomic<bool> counting_everywhere{false};
std::atomic<std::uint64_t> everywhere_own{0}, everywhere_middleware{0}, everywhere_other{0};
const void* own_base = nullptr;    // load address of this executable
std::atomic<int> trace_left{0};    // MAPLESS_ALLOC_TRACE=N: stacks of the first N counted allocations

bool is_allocator(const char* name) {
  for (const char* a : {"malloc", "calloc", "realloc", "memalign", "aligned_alloc", "posix_memalign"}) {
    if (std::strcmp(name, a) == 0) return true;
  }
  return false;
}

bool is_runtime(const char* file) { return std::strstr(file, "/libc.so") || std::strstr(file, "/libstdc++.so"); }

bool is_middleware(const char* file) { return std::strstr(file, "/libfastrtps.so") || std::strstr(file, "/libfastcdr.so"); }

// Whether frames [from, n) come from Fast DDS's reader history computing a sample's key: it
// deserializes the sample with our generated code into a key object of its own, whose sequences
// grow with the samples (the middleware's memory, not ours to size).
bool keyed_by_middleware(void* const* frames, int from, int n) {
  Dl_info info;
  int j = from;
  while (j < n && dladdr(frames[j], &info) && info.dli_fbase == own_base) ++j;
  // The first few frames of the middleware that called our code (a local function may come first).
  for (int k = j; k < n && k < j + 3; ++k) {
    if (!dladdr(frames[k], &info) || !info.dli_fname || !is_middleware(info.dli_fname)) return false;
    if (info.dli_sname && std::strstr(info.dli_sname, "DataReaderHistory")) return true;
  }
  return false;
}

void attribute() {
  void* frames[32];
  const int n = backtrace(frames, 32);
  // Past the allocator entry point (an exported symbol of this executable), then past libc and
  // libstdc++ (operator new, std internals): the caller whose code asked for the memory.
  int i = 0;
  Dl_info info;
  while (i < n && !(dladdr(frames[i], &info) && info.dli_sname && is_allocator(info.dli_sname))) ++i;
  ++i;
  while (i < n && dladdr(frames[i], &info) && info.dli_fname && is_runtime(info.dli_fname)) ++i;
  const bool here = counting;  // this thread's own count, else the process-wide one
  if (i >= n || !dladdr(frames[i], &info) || !info.dli_fname) {
    here ? ++counts.other : ++everywhere_other;
  } else if (info.dli_fbase == own_base && !keyed_by_middleware(frames, i + 1, n)) {
    here ? ++counts.own : ++everywhere_own;
  } else if (info.dli_fbase == own_base) {
    here ? ++counts.middleware : ++everywhere_middleware;
  } else if (is_middleware(info.dli_fname)) {
    here ? ++counts.middleware : ++everywhere_middleware;
  } else {
    here ? ++counts.other : ++everywhere_other;
  }
  if (trace_left.fetch_sub(1) > 0) {
    static const char kSep[] = "--- counted allocation\n";
    (void)!write(2, kSep, sizeof kSep - 1);
    backtrace_symbols_fd(frames, n, 2);
  }
}

void count_one() {
  if ((!counting && !counting_everywhere.load(std::memory_order_relaxed)) || inside) return;
  inside = true;
  attribute();
  inside = false;
}

}  // namespace

namespace {
void prepare_counting() {
  trace_left = 0;
  if (const char* t = std::getenv("MAPLESS_ALLOC_TRACE")) trace_left = std::atoi(t);
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&start_counting_allocations), &info)) own_base = info.dli_fbase;
  void* warm[2];
  backtrace(warm, 2);  // loads what backtrace needs before counting starts
}
}  // namespace

void start_counting_allocations() {
  prepare_counting();
  counts = {};
  counting = true;
}

void start_counting_allocations_everywhere() {
  prepare_counting();
  everywhere_own = everywhere_middleware = everywhere_other = 0;
  counting_everywhere = true;
}

AllocationCounts counted_allocations_everywhere() {
  return {everywhere_own.load(), everywhere_middleware.load(), everywhere_other.load()};
}

AllocationCounts stop_counting_allocations_everywhere() {
  counting_everywhere = false;
  return counted_allocations_everywhere();
}

AllocationCounts counted_allocations() { return counts; }

AllocationCounts stop_counting_allocations() {
  counting = false;
  return counts;
}

}  // namespace mapless::test

// Defined in the executable, these take the place of libc's for every library in the process.
extern "C" {
void* malloc(std::size_t n) {
  mapless::test::count_one();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  mapless::test::count_one();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  mapless::test::count_one();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t align, std::size_t n) {
  mapless::test::count_one();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  mapless::test::count_one();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  mapless::test::count_one();
  void* p = __libc_memalign(align, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
