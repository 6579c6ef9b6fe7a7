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

// Index of the last node with codes[k] <= code, or -1. REQUIRES: n > 0.
// The nodes of code's bucket are [lo, hi); nodes before lo have smaller
// codes, nodes from hi on larger ones (sorted), so a search from lo - 1 by
// halving steps over the whole array finds the answer with a fixed number
// of probes (no data-dependent branch: the selects become cmov). Probes
// past the end are clamped to n - 1, which is correct: if codes[n - 1] <=
// code then n - 1 is the answer.
inline int64_t LastNodeAtOrBefore(const PairView& p, uint64_t code) noexcept {
  int64_t pos = static_cast<int64_t>(p.dir[code >> p.dir_shift]) - 1;
  const int64_t last = static_cast<int64_t>(p.n) - 1;
  for (int s = p.search_steps - 1; s >= 0; --s) {
    int64_t probe = pos + (int64_t{1} << s);
    probe = probe < last ? probe : last;
    pos = p.codes[probe] <= code ? probe : pos;
  }
  return pos;
}

// Index of the node that contains key `code`, or -1.
inline int64_t FindNode(const PairView& p, uint64_t code) noexcept {
  if (p.n == 0) return -1;
  const int64_t k = LastNodeAtOrBefore(p, code);
  const int64_t ks = k < 0 ? 0 : k;
  const bool hit = (k >= 0) & (code - p.codes[ks] <= p.span_mask[p.levels[ks]]);
  return hit ? k : -1;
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

// Applies the fold (if any) to 6D cell indices c, in place. Branch-free:
// whether a random query lies in the reflected half is unpredictable.
inline void FoldCell(const PairView& p, uint32_t* c) noexcept {
  const uint32_t flip = -static_cast<uint32_t>(p.folded & (c[1] >= p.axis_cells[1]));
  const uint32_t top = p.grid_y - 1;
  c[1] ^= (c[1] ^ (top - c[1])) & flip;
  c[4] ^= (c[4] ^ (top - c[4])) & flip;
}

// The key's Morton code (table_view.h: spread tables).
inline uint64_t KeyCode(const PairView& p, const uint32_t* c) noexcept {
  return p.spread[0][c[0]] + p.spread[1][c[1]] + p.spread[2][c[2]] + p.spread[3][c[3]] +
         p.spread[4][c[4]] + p.spread[5][c[5]];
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
// count) is colliding. REQUIRES: indices in range. Branch-free for 6D and
// 4D: the node's payload is read whether or not the node contains the key
// (a valid node index either way) and combined with the hit bit.
inline bool CellCollides(const PairView& p, const uint32_t* c_in) noexcept {
  if (p.n == 0) return false;
  uint32_t c[6];
  for (int i = 0; i < 6; ++i) c[i] = c_in[i];
  FoldCell(p, c);
  const uint64_t code = KeyCode(p, c);
  const int64_t k = LastNodeAtOrBefore(p, code);
  const int64_t ks = k < 0 ? 0 : k;
  const bool hit = (k >= 0) & (code - p.codes[ks] <= p.span_mask[p.levels[ks]]);
  if (p.dims == 5) return hit && NodeCollides(p, ks, c);
  return hit & NodeCollides(p, ks, c);
}

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_PAIR_LOOKUP_H_
