// Memory for the big read-mostly arrays of an open table, backed by
// transparent huge pages where the kernel allows it (madvise). A query
// makes a handful of dependent loads spread over tens of MiB; with 4 KiB
// pages nearly every one also misses the TLB, with 2 MiB pages almost none.
#ifndef CTAB_RUNTIME_SRC_HUGE_PAGES_H_
#define CTAB_RUNTIME_SRC_HUGE_PAGES_H_

#include <sys/mman.h>

#include <cstddef>
#include <new>

namespace ctab::rt {

// Below this, huge pages buy nothing (the array fits the TLB's reach).
inline constexpr size_t kHugePageMin = size_t{2} << 20;

// Anonymous, zero-filled, huge-page-advised memory of at least `bytes`;
// nullptr on failure. Free with FreeHuge(p, bytes).
inline void* AllocHuge(size_t bytes) {
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return nullptr;
  ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: failure leaves 4 KiB pages
  return p;
}
inline void FreeHuge(void* p, size_t bytes) { ::munmap(p, bytes); }

// std::allocator that uses AllocHuge for large blocks.
template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT
  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePageMin) return static_cast<T*>(::operator new(bytes));
    void* p = AllocHuge(bytes);
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) noexcept {
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePageMin) {
      ::operator delete(p);
    } else {
      FreeHuge(p, bytes);
    }
  }
  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
};

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_HUGE_PAGES_H_
