#include "counting_allocator.hpp"

#include <cerrno>
#include <cstddef>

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
thread_local std::uint64_t allocations = 0;

}  // namespace

void start_counting_allocations() {
  allocations = 0;
  counting = true;
}

std::uint64_t stop_counting_allocations() {
  counting = false;
  return allocations;
}

void count_one() {
  if (counting) ++allocations;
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
