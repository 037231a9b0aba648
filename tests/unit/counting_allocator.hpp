#pragma once
// Global operator new/delete replaced by counting versions, for the tests that prove a control
// step never allocates. Include it in exactly one source file of a test binary: its operator
// definitions are that binary's one replacement. Counting runs while `counting` is true
// (CountingWindow sets it for a scope).
#include <atomic>
#include <cstdlib>
#include <new>

namespace sb::test::alloc {

inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};
inline std::atomic<long> deallocations{0};

inline void* counted(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
inline void* counted_aligned(std::size_t n, std::align_val_t align) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  const auto a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
inline void counted_free(void* p) {
  if (p != nullptr && counting.load(std::memory_order_relaxed)) deallocations.fetch_add(1);
  std::free(p);
}

struct CountingWindow {
  CountingWindow() {
    allocations = 0;
    deallocations = 0;
    counting = true;
  }
  ~CountingWindow() { counting = false; }
  CountingWindow(const CountingWindow&) = delete;
  CountingWindow& operator=(const CountingWindow&) = delete;
};

}  // namespace sb::test::alloc

void* operator new(std::size_t n) {
  return sb::test::alloc::counted(n);
}
void* operator new[](std::size_t n) {
  return sb::test::alloc::counted(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return sb::test::alloc::counted(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return sb::test::alloc::counted(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) {
  return sb::test::alloc::counted_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return sb::test::alloc::counted_aligned(n, a);
}
void operator delete(void* p) noexcept {
  sb::test::alloc::counted_free(p);
}
void operator delete[](void* p) noexcept {
  sb::test::alloc::counted_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  sb::test::alloc::counted_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  sb::test::alloc::counted_free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  sb::test::alloc::counted_free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  sb::test::alloc::counted_free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  sb::test::alloc::counted_free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  sb::test::alloc::counted_free(p);
}
