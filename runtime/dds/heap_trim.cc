#include "runtime/dds/heap_trim.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "runtime/dds/dds_env.h"

namespace ctab::dds {

bool HeapTrim::Supported() {
#if defined(__GLIBC__)
  return true;
#else
  return false;
#endif
}

bool HeapTrim::Maybe(int64_t now_ns, uint64_t released) {
  if (interval_ns_ <= 0 || !Supported()) return false;
  if (last_ns_ < 0) last_ns_ = now_ns;  // the first interval starts here
  if (now_ns - last_ns_ < interval_ns_ || released == released_seen_) return false;
#if defined(__GLIBC__)
  const int64_t t0 = MonotonicNs();
  malloc_trim(0);
  const int64_t took = MonotonicNs() - t0;
  if (took > longest_ns_.load(std::memory_order_relaxed)) {
    longest_ns_.store(took, std::memory_order_relaxed);
  }
#endif
  trims_.fetch_add(1, std::memory_order_relaxed);
  last_ns_ = now_ns;
  released_seen_ = released;
  return true;
}

bool LimitMallocArenas(int arenas) {
  if (arenas <= 0) return true;
#if defined(__GLIBC__)
  return mallopt(M_ARENA_MAX, arenas) == 1;
#else
  return false;
#endif
}

}  // namespace ctab::dds
