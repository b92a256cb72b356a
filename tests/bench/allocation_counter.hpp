#pragma once

// Counts every heap allocation of the program, so a bench can show that
// hot-loop code makes none: include in the bench's one source file (it
// replaces the global operator new and delete) and read `allocations`.

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace leadtime::benchmarks {
inline std::atomic<std::uint64_t> allocations{0};
}

void* operator new(std::size_t n) {
  leadtime::benchmarks::allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
