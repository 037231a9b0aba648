#pragma once
// Counts heap allocations while a CountAllocations is alive, to prove that an I/O path never
// allocates. Include it in exactly one source file of a test binary: it replaces malloc, calloc
// and realloc (forwarding to glibc's __libc_* entry points); the default operator new calls
// malloc, so C++ allocations are counted too. Under AddressSanitizer, which owns malloc itself,
// nothing is replaced and kAllocationCounting is false.
#include <atomic>
#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
namespace sb::test {
inline constexpr bool kAllocationCounting = false;
}
#else
namespace sb::test {
inline constexpr bool kAllocationCounting = true;
inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocations{0};
inline void count_one() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace sb::test

// glibc's own entry points, so the counting wrappers below can forward to them.
extern "C" void* __libc_malloc(std::size_t);               // NOLINT(bugprone-reserved-identifier)
extern "C" void* __libc_calloc(std::size_t, std::size_t);  // NOLINT(bugprone-reserved-identifier)
extern "C" void* __libc_realloc(void*, std::size_t);       // NOLINT(bugprone-reserved-identifier)
extern "C" void* malloc(std::size_t n) noexcept {
  sb::test::count_one();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) noexcept {
  sb::test::count_one();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) noexcept {
  sb::test::count_one();
  return __libc_realloc(p, n);
}
#endif

namespace sb::test {

class CountAllocations {
 public:
#if defined(__SANITIZE_ADDRESS__)
  long stop() {
    return 0;
  }
#else
  CountAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() {
    g_counting = false;
  }
  // Ends counting; how many allocations happened since construction.
  long stop() {
    g_counting = false;
    return g_allocations.load();
  }
#endif
};

}  // namespace sb::test
