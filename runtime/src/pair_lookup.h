// The per-pair lookup of a 6D cell in a verified table (schemas/table_format.md
// "Meaning"): fold, Morton-encode the key axes, find the node, check the
// payload. Inline because it is the whole query path. noexcept, no
// allocation, no lock: reads only the immutable view.
#ifndef CTAB_RUNTIME_SRC_PAIR_LOOKUP_H_
#define CTAB_RUNTIME_SRC_PAIR_LOOKUP_H_

#include <cstdint>
#include <cstring>

#include "runtime/src/table_view.h"

namespace ctab::rt {

// Index of the node that contains key `code`, or -1.
inline int64_t FindNode(const PairView& p, uint64_t code) noexcept {
  const uint64_t bucket = code >> p.dir_shift;
  const uint32_t lo = p.dir[bucket];
  uint32_t len = p.dir[bucket + 1] - lo;
  // Last node with codes[k] <= code. Nodes of this bucket are [lo, lo + len);
  // if none of them qualifies the candidate is lo - 1, a node from an
  // earlier bucket that may extend into this one.
  int64_t k;
  if (len == 0) {
    k = static_cast<int64_t>(lo) - 1;
  } else {
    const uint64_t* base = p.codes + lo;
    // Branch-free lower search: the compiler turns the select into cmov.
    while (len > 1) {
      const uint32_t half = len / 2;
      base = base[half] <= code ? base + half : base;
      len -= half;
    }
    k = (base - p.codes) - (*base > code ? 1 : 0);
  }
  if (k < 0) return -1;
  return code - p.codes[k] <= p.span_mask[p.levels[k]] ? k : -1;
}

inline uint32_t IntervalEnd(const PairView& p, uint64_t j, int which) noexcept {
  if (p.interval_width == 1) return p.intervals[2 * j + which];
  uint16_t v;
  std::memcpy(&v, p.intervals + 4 * j + 2 * which, 2);
  return v;
}

inline uint64_t SliceIdOf(const PairView& p, uint64_t k) noexcept {
  switch (p.slice_id_width) {
    case 1: return p.slice_ids[k];
    case 2: {
      uint16_t v;
      std::memcpy(&v, p.slice_ids + 2 * k, 2);
      return v;
    }
    default: {
      uint32_t v;
      std::memcpy(&v, p.slice_ids + 4 * k, 4);
      return v;
    }
  }
}

// Applies the fold (if any) to 6D cell indices c, in place.
inline void FoldCell(const PairView& p, uint32_t* c) noexcept {
  if (p.folded && c[1] >= p.axis_cells[1]) {
    c[1] = p.grid_y - 1 - c[1];
    c[4] = p.grid_y - 1 - c[4];
  }
}

inline uint64_t KeyCode(const PairView& p, const uint32_t* c) noexcept {
  uint32_t key[6];
  for (int i = 0; i < 6; ++i) key[i] = c[p.key_axes[i]];
  return p.space.Encode(key);
}

// Payload test of node k for (already folded) cell c.
inline bool NodeCollides(const PairView& p, int64_t k, const uint32_t* c) noexcept {
  if (p.dims == 6) return true;
  if (p.dims == 5) {
    const uint32_t s = c[p.split0];
    const uint32_t e = p.interval_offsets[k + 1];
    for (uint32_t j = p.interval_offsets[k]; j < e; ++j) {
      if (s < IntervalEnd(p, j, 0)) return false;  // sorted: no later interval holds s
      if (s <= IntervalEnd(p, j, 1)) return true;
    }
    return false;
  }
  const uint64_t bit = uint64_t{c[p.split0]} * p.slice_cols + c[p.split1];
  const uint64_t word = p.slices[SliceIdOf(p, k) * p.words_per_slice + bit / 64];
  return (word >> (bit % 64)) & 1u;
}

// True if 6D cell c (unfolded: a.x a.y a.z b.x b.y b.z, each < its grid
// count) is colliding. REQUIRES: indices in range.
inline bool CellCollides(const PairView& p, const uint32_t* c_in) noexcept {
  uint32_t c[6];
  for (int i = 0; i < 6; ++i) c[i] = c_in[i];
  FoldCell(p, c);
  const int64_t k = FindNode(p, KeyCode(p, c));
  return k >= 0 && NodeCollides(p, k, c);
}

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_PAIR_LOOKUP_H_
