#pragma once
// Counts every heap allocation of the test executable that includes this header, by replacing the
// global operator new. Include it in exactly one source file of an executable of its own: the
// replacement is for the whole program.
#include <cstdlib>
#include <new>

namespace flatnav::test {
inline int allocation_count = 0;  ///< operator new calls so far
}  // namespace flatnav::test

void* operator new(std::size_t size) {
  ++flatnav::test::allocation_count;
  if (void* p = std::malloc(size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
