#pragma once
// Counts every heap allocation of the test executable that includes this header: it replaces the
// global operator new and, with glibc, malloc itself (Eigen's dynamic matrices allocate through
// malloc, not new), so that a test can link the real library and still see any allocation in it.
// Include it in exactly one source file of an executable of its own: the replacements are for the
// whole program. Under a sanitizer, which owns malloc, only operator new is counted
// (kCountsMalloc is false).
#include <cstdlib>
#include <new>

namespace flatnav::test {
inline int allocation_count = 0;  ///< Allocations so far (operator new, and malloc where counted).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kCountsMalloc = false;
#else
inline constexpr bool kCountsMalloc = true;
#endif
}  // namespace flatnav::test

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
void* operator new(std::size_t size) {
  ++flatnav::test::allocation_count;
  if (void* p = std::malloc(size)) return p;
  throw std::bad_alloc();
}
#else
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  ++flatnav::test::allocation_count;
  return __libc_malloc(size);
}
void* operator new(std::size_t size) {
  if (void* p = malloc(size)) return p;  // counted there
  throw std::bad_alloc();
}
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
