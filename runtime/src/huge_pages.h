// Memory for the big read-mostly arrays of an open table, backed by
// transparent huge pages where the kernel allows it (madvise). A query
// makes a handful of dependent loads spread over tens of MiB; with 4 KiB
// pages nearly every one also misses the TLB, with 2 MiB pages almost none.
#ifndef CTAB_RUNTIME_SRC_HUGE_PAGES_H_
#define CTAB_RUNTIME_SRC_HUGE_PAGES_H_

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <new>

namespace ctab::rt {

// Below this, huge pages buy nothing (the array fits the TLB's reach).
inline constexpr size_t kHugePageMin = size_t{2} << 20;

// Anonymous, zero-filled, huge-page-advised memory of at least `bytes`;
// nullptr on failure. Free with FreeHuge(p, bytes).
// The block starts on a 2 MiB boundary (over-mapped by 2 MiB, head and
// tail unmapped), so every 2 MiB of it can be one huge page: the kernel
// backs only aligned 2 MiB ranges with one. Measured with the 1 MiB
// bitmaps of two_delta 5D/6D in a 2 MiB aligned block (pair_bitmap.cc)
// against a 1 MiB malloc block, 3 alternating runs (query_bench
// --benchmark_filter='Latency.*warm', 2026-12-14 21:29 UTC, load 0.9):
// warm p99.9 383-396 -> 349-362 ns, p99 160-168 -> 154-163, p50 equal.
inline constexpr size_t kHugePageSize = size_t{2} << 20;
inline void* AllocHuge(size_t bytes) {
  const size_t span = bytes + kHugePageSize;
  void* m = ::mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) return nullptr;
  const uintptr_t base = reinterpret_cast<uintptr_t>(m);
  const uintptr_t start = (base + kHugePageSize - 1) & ~(uintptr_t{kHugePageSize} - 1);
  // The kept part ends on a page boundary (munmap needs one; FreeHuge's
  // munmap of `bytes` covers the rounded-up last page).
  const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  const size_t kept = (bytes + page - 1) / page * page;
  const size_t head = start - base, tail = span - head - kept;
  if (head > 0) ::munmap(m, head);
  if (tail > 0) ::munmap(reinterpret_cast<void*>(start + kept), tail);
  void* p = reinterpret_cast<void*>(start);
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
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_HUGE_PAGES_H_
