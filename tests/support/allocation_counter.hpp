#pragma once
// Counts the program's heap allocations: replaces the global operator new
// and delete, so include it from exactly one source file of a test program
// (it defines them, it does not only declare them).

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace cpatch::testing::detail {
inline std::atomic<long> allocation_count{0};
}  // namespace cpatch::testing::detail

void* operator new(std::size_t size) {
  cpatch::testing::detail::allocation_count.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
// operator new above is malloc, so free is the matching release; GCC cannot
// see that across the replacement and warns under the sanitizers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace cpatch::testing {

/// Heap allocations made while `f` runs (on any thread).
template <typename F>
long allocations_in(F&& f) {
  const long before = detail::allocation_count.load();
  f();
  return detail::allocation_count.load() - before;
}

}  // namespace cpatch::testing
