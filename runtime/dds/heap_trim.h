// Giving the heap memory the server has freed back to the system.
//
// glibc's malloc keeps what is freed in its arenas and returns to the
// kernel only a free top of an arena beyond M_TRIM_THRESHOLD; free pages
// between live allocations stay resident. A server whose clients come and
// go frees, with each departed client, what Cyclone DDS allocated for it
// (its proxy participant and endpoints, the routed reply writer) in the
// arenas of the threads that made them, and a later client's allocations
// fit those holes only in part: the resident size creeps up although the
// heap in use does not (docs/benchmarks.md, the soak). malloc_trim(0)
// walks every arena and releases (madvise) every whole free page in it.
//
// HeapTrim decides when: at most once per interval, and only when clients
// were released since the last trim (that is when there is much to give
// back). Maybe is called from the server's version thread, never from the
// query thread: malloc_trim holds each arena's lock while it walks it, so
// an allocation in that arena (a reply's write) waits for it; the query
// thread then waits at most that once, not every query.
//
// LimitMallocArenas caps glibc's arenas (M_ARENA_MAX; by default up to 8
// per core, one per thread that allocates, each growing and fragmenting
// on its own). The server has two threads of its own and Cyclone's dozen,
// which mostly allocate what another thread frees. Called before any
// thread starts (ctab serve: first thing).
//
// Not glibc: Maybe and LimitMallocArenas do nothing (and count nothing).
//
// Thread safety: Maybe from one thread; the counters from any thread.
#ifndef CTAB_RUNTIME_DDS_HEAP_TRIM_H_
#define CTAB_RUNTIME_DDS_HEAP_TRIM_H_

#include <atomic>
#include <cstdint>

namespace ctab::dds {

class HeapTrim {
 public:
  // interval_ns <= 0: never trims.
  explicit HeapTrim(int64_t interval_ns) : interval_ns_(interval_ns) {}

  // released: clients released so far (a counter). Trims if the interval
  // has passed since the last trim (or the start) and released changed.
  // True if it trimmed.
  bool Maybe(int64_t now_ns, uint64_t released);

  // Trims so far, and the longest one (ns).
  uint64_t trims() const { return trims_.load(std::memory_order_relaxed); }
  int64_t longest_ns() const { return longest_ns_.load(std::memory_order_relaxed); }

  // Whether this build can trim (glibc).
  static bool Supported();

 private:
  int64_t interval_ns_;
  int64_t last_ns_ = -1;       // the last trim, or the first call
  uint64_t released_seen_ = 0;  // released at the last trim
  std::atomic<uint64_t> trims_{0};
  std::atomic<int64_t> longest_ns_{0};
};

// arenas >= 1: at most that many malloc arenas; 0: glibc's default. False
// if it could not be set (not glibc, or mallopt refused).
bool LimitMallocArenas(int arenas);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_HEAP_TRIM_H_
