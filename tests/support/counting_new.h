#pragma once
// Allocation tests: replaces the global operator new/delete with malloc/free versions that
// count operator new calls while counting is on. Include it in exactly one source file of a test
// executable (it defines the replaceable global operators), and first, before <gtest/gtest.h>:
// the pragma below must precede the code it silences. The operators pair malloc with free
// correctly; GCC 12's -Wmismatched-new-delete cannot see through the replacement once it inlines
// them into gtest's `new TestClass` and warns (an error under -Werror in the sanitizer build).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include <atomic>
#include <cstdlib>
#include <new>

namespace ctr::test_support {

inline std::atomic<bool> g_counting_allocations{false};
inline std::atomic<long> g_allocations{0};

/// Starts counting operator new calls, from zero.
inline void startCountingAllocations() {
  g_allocations.store(0);
  g_counting_allocations.store(true);
}
/// Stops counting and returns the number of operator new calls since the start.
inline long stopCountingAllocations() {
  g_counting_allocations.store(false);
  return g_allocations.load();
}

}  // namespace ctr::test_support

void* operator new(std::size_t n) {
  if (ctr::test_support::g_counting_allocations.load(std::memory_order_relaxed))
    ctr::test_support::g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
