// The per-pair lookup of a 6D cell in a verified table (schemas/table_format.md
// "Meaning"): fold, Morton-encode the key axes, find the node, check the
// payload. Inline because it is the whole query path. noexcept, no
// allocation, no lock: reads only the immutable view.
#ifndef CTAB_RUNTIME_SRC_PAIR_LOOKUP_H_
#define CTAB_RUNTIME_SRC_PAIR_LOOKUP_H_

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "runtime/src/pair_directory.h"
#include "runtime/src/table_view.h"

namespace ctab::rt {

// Index of the last node with codes[k] <= code, or -1, searching from
// node lo - 1 with `steps` halving probes. REQUIRES: n > 0; nodes before lo
// have codes <= code; fewer than 2^steps nodes from lo on have codes <=
// code (both hold for a search entry's lo and search_steps, and for lo = 0,
// full_steps). No data-dependent branch: the selects become cmov. Probes
// past the end are clamped to n - 1, which is correct: if codes[n - 1] <=
// code then n - 1 is the answer.
inline int64_t LastNodeFrom(const PairView& p, int64_t lo, int steps, uint64_t code) noexcept {
  int64_t pos = lo - 1;
  const int64_t last = static_cast<int64_t>(p.n) - 1;
  for (int s = steps - 1; s >= 0; --s) {
    int64_t probe = pos + (int64_t{1} << s);
    probe = probe < last ? probe : last;
    pos = p.codes[probe] <= code ? probe : pos;
  }
  return pos;
}

// The same over the whole node array (no directory). REQUIRES: n > 0.
inline int64_t LastNodeAtOrBefore(const PairView& p, uint64_t code) noexcept {
  return LastNodeFrom(p, 0, p.full_steps, code);
}

// Index of the node that contains key `code`, or -1 (plain search).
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

// True if node k's interval list holds split-axis index v (5D).
inline bool IntervalsHold(const PairView& p, uint64_t k, uint32_t v) noexcept {
  const uint32_t e = p.interval_offsets[k + 1];
  for (uint32_t j = p.interval_offsets[k]; j < e; ++j) {
    if (v < IntervalEnd(p, j, 0)) return false;  // sorted: no later interval holds v
    if (v <= IntervalEnd(p, j, 1)) return true;
  }
  return false;
}

// Bit index of (folded) cell c in its 4D bitmap slice.
inline uint64_t SliceBit(const PairView& p, const uint32_t* c) noexcept {
  return uint64_t{c[p.split0]} * p.slice_cols + c[p.split1];
}

// True if row-coded slice `id` (< row_slice_count) holds cell (r, col):
// one 8-byte load at the byte of the row's field (the section's guard word
// keeps it inside), lo <= col <= hi. The empty code (1, 0) holds nothing.
inline bool RowSliceHolds(const PairView& p, uint64_t id, uint32_t r, uint32_t col) noexcept {
  const uint64_t pos = (id * p.slice_rows + r) * static_cast<uint64_t>(p.row_field_bits);
  uint64_t v;
  std::memcpy(&v, p.row_slices + pos / 8, 8);
  v >>= pos % 8;
  const uint32_t lo = static_cast<uint32_t>(v) & p.row_end_mask;
  const uint32_t hi = static_cast<uint32_t>(v >> p.row_end_bits) & p.row_end_mask;
  return (lo <= col) & (col <= hi);
}

// True if 4D slice `id` (either kind) holds (folded) cell c. The kind test
// is well predicted: nearly every slice of a real table is row-coded, and
// a version 1 table has none.
inline bool SliceHolds(const PairView& p, uint64_t id, const uint32_t* c) noexcept {
  if (id < p.row_slice_count) [[likely]] {
    return RowSliceHolds(p, id, c[p.split0], c[p.split1]);
  }
  const uint64_t bit = SliceBit(p, c);
  const uint64_t word = p.slices[(id - p.row_slice_count) * p.words_per_slice + bit / 64];
  return (word >> (bit % 64)) & 1u;
}

// Payload test of node k for (already folded) cell c.
inline bool NodeCollides(const PairView& p, int64_t k, const uint32_t* c) noexcept {
  if (p.dims == 6) return true;
  if (p.dims == 5) return IntervalsHold(p, static_cast<uint64_t>(k), c[p.split0]);
  return SliceHolds(p, SliceIdOf(p, static_cast<uint64_t>(k)), c);
}

// The answer through the search, for a search entry (pair_directory.h).
// Out of line of the hot path: boundary blocks only.
[[gnu::noinline]] inline bool SearchCollides(const PairView& p, uint64_t code, const uint32_t* c,
                                             uint32_t entry) noexcept {
  const int64_t k = LastNodeFrom(p, entry & kDirLoMask, p.search_steps, code);
  const int64_t ks = k < 0 ? 0 : k;
  const bool hit = (k >= 0) & (code - p.codes[ks] <= p.span_mask[p.levels[ks]]);
  return hit && NodeCollides(p, ks, c);
}

// A resolved 4D directory payload (pair_directory.h) says where the slice
// starts, so the query multiplies nothing that depends on the entry:
//   row-coded: the stream bit of its row 0 field (id * rows * F);
//   bitmap:    kDirBitmap | its first word in SLICES ((id - row count) * W).
// Both below kDirBitmap; a slice whose start does not fit gets kNoDirPayload
// and its blocks become search entries (BuildPairDirectory).
inline constexpr uint32_t kDirBitmap = uint32_t{1} << 29;
inline constexpr uint64_t kNoDirPayload = ~uint64_t{0};

inline uint64_t SliceDirPayload(const PairView& p, uint64_t id) noexcept {
  if (id < p.row_slice_count) {
    const uint64_t bit = id * p.slice_rows * static_cast<uint64_t>(p.row_field_bits);
    return bit < kDirBitmap ? bit : kNoDirPayload;
  }
  const uint64_t word = (id - p.row_slice_count) * p.words_per_slice;
  return word < kDirBitmap ? kDirBitmap | word : kNoDirPayload;
}

// True if the slice at directory payload `payload` holds row r, column col
// (the folded cell's split-axis indices).
inline bool PayloadHoldsAt(const PairView& p, uint32_t payload, uint32_t r, uint32_t col) noexcept {
  if ((payload & kDirBitmap) == 0) [[likely]] {
    const uint64_t pos = payload + uint64_t{r} * static_cast<uint64_t>(p.row_field_bits);
    uint64_t v;
    std::memcpy(&v, p.row_slices + pos / 8, 8);
    v >>= pos % 8;
    const uint32_t field = static_cast<uint32_t>(v);
    const auto lo = static_cast<int32_t>(field & p.row_end_mask);
    const auto hi = static_cast<int32_t>((field >> p.row_end_bits) & p.row_end_mask);
    // lo <= col <= hi with one sign test (all values < 2^10); the empty
    // code (1, 0) fails it for every col.
    const int32_t x = static_cast<int32_t>(col);
    return ((x - lo) | (hi - x)) >= 0;
  }
  const uint64_t bit = uint64_t{r} * p.slice_cols + col;
  const uint64_t word = p.slices[(payload & (kDirBitmap - 1)) + bit / 64];
  return (word >> (bit % 64)) & 1u;
}

// True if the slice at directory payload `payload` holds (folded) cell c.
inline bool PayloadHolds(const PairView& p, uint32_t payload, const uint32_t* c) noexcept {
  return PayloadHoldsAt(p, payload, c[p.split0], c[p.split1]);
}

// The address PayloadHolds reads, for prefetching (the batch).
inline const void* PayloadReadAddress(const PairView& p, uint32_t payload,
                                      const uint32_t* c) noexcept {
  if ((payload & kDirBitmap) == 0) {
    return p.row_slices +
           (payload + uint64_t{c[p.split0]} * static_cast<uint64_t>(p.row_field_bits)) / 8;
  }
  return p.slices + (payload & (kDirBitmap - 1)) + SliceBit(p, c) / 64;
}

// The answer of a resolved (hit or empty) entry for folded cell c.
// Branch-free for 6D; 4D branches only on the slice kind: an empty 4D entry
// carries slice 0's payload (slice 0 exists whenever a node does) and its
// hit bit is 0.
inline bool ResolvedCollides(const PairView& p, uint32_t entry, const uint32_t* c) noexcept {
  const bool hit = (entry & kDirHit) != 0;
  if (p.dims == 6) return hit;
  if (p.dims == 4) return hit & PayloadHolds(p, entry & kDirPayloadMask, c);
  return hit && IntervalsHold(p, entry & kDirPayloadMask, c[p.split0]);
}

// Bit of folded cell c with key code `code` in the pair's resolved bitmap
// (pair_bitmap.h): the code itself (6D), code * m + c[split0] (5D).
template <int kDims>
inline uint64_t BitmapIndexAs(const PairView& p, uint64_t code, const uint32_t* c) noexcept {
  if constexpr (kDims == 5) {
    return code * p.bitmap_cells_per_key + c[p.split0];
  } else if constexpr (kDims == 4) {
    return code * p.bitmap_cells_per_key + SliceBit(p, c);
  } else {
    return code;
  }
}
inline uint64_t BitmapIndex(const PairView& p, uint64_t code, const uint32_t* c) noexcept {
  if (p.dims == 4) return BitmapIndexAs<4>(p, code, c);
  return p.dims == 5 ? BitmapIndexAs<5>(p, code, c) : BitmapIndexAs<6>(p, code, c);
}
inline bool BitmapBit(const uint64_t* w, uint64_t i) noexcept {
  return (w[i >> 6] >> (i & 63)) & 1u;
}

// Queries a batch call maps (and prefetches for) before it reads any of
// their table words: enough misses in flight to cover DRAM latency.
inline constexpr size_t kBatchBlock = 16;

// The directory entry of key code `code`.
inline uint32_t DirEntry(const PairView& p, uint64_t code) noexcept {
  return p.dir[code >> p.dir_shift];
}

// True if folded cell c with key code `code` is colliding. REQUIRES: n > 0.
inline bool CodeCollides(const PairView& p, uint64_t code, const uint32_t* c) noexcept {
  if (!p.bitmap.empty()) return BitmapBit(p.bitmap.data(), BitmapIndex(p, code, c));
  const uint32_t e = DirEntry(p, code);
  if (e & kDirSearch) [[unlikely]] return SearchCollides(p, code, c, e);
  return ResolvedCollides(p, e, c);
}

// True if 6D cell c (unfolded: a.x a.y a.z b.x b.y b.z, each < its grid
// count) is colliding. REQUIRES: indices in range.
inline bool CellCollides(const PairView& p, const uint32_t* c_in) noexcept {
  if (p.n == 0) return false;
  uint32_t c[6];
  for (int i = 0; i < 6; ++i) c[i] = c_in[i];
  FoldCell(p, c);
  return CodeCollides(p, KeyCode(p, c), c);
}

// CellCollides for a pair whose layout is known at compile time (dims ==
// p.dims): the query fast path picks the instance once per query by a
// predictable switch, so the hot path carries no layout tests.
template <int kDims>
inline bool CellCollidesAs(const PairView& p, const uint32_t* c_in) noexcept {
  if (p.n == 0) return false;
  uint32_t c[6];
  for (int i = 0; i < 6; ++i) c[i] = c_in[i];
  FoldCell(p, c);
  const uint64_t code = KeyCode(p, c);
  // The table decides: predictable.
  if (!p.bitmap.empty()) return BitmapBit(p.bitmap.data(), BitmapIndexAs<kDims>(p, code, c));
  const uint32_t e = DirEntry(p, code);
  if (e & kDirSearch) [[unlikely]] return SearchCollides(p, code, c, e);
  const bool hit = (e & kDirHit) != 0;
  if constexpr (kDims == 6) {
    return hit;
  } else if constexpr (kDims == 4) {
    return hit & PayloadHolds(p, e & kDirPayloadMask, c);
  } else {
    return hit && IntervalsHold(p, e & kDirPayloadMask, c[p.split0]);
  }
}

// The same through the directory only (no bitmap): the reference the
// bitmap is tested against besides the plain search.
inline bool CellCollidesByDirectory(const PairView& p, const uint32_t* c_in) noexcept {
  if (p.n == 0) return false;
  uint32_t c[6];
  for (int i = 0; i < 6; ++i) c[i] = c_in[i];
  FoldCell(p, c);
  const uint64_t code = KeyCode(p, c);
  const uint32_t e = DirEntry(p, code);
  if (e & kDirSearch) return SearchCollides(p, code, c, e);
  return ResolvedCollides(p, e, c);
}

// The same through the plain search only (no directory): the reference the
// directory is tested against.
inline bool CellCollidesBySearch(const PairView& p, const uint32_t* c_in) noexcept {
  if (p.n == 0) return false;
  uint32_t c[6];
  for (int i = 0; i < 6; ++i) c[i] = c_in[i];
  FoldCell(p, c);
  const int64_t k = FindNode(p, KeyCode(p, c));
  return k >= 0 && NodeCollides(p, k, c);
}

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_PAIR_LOOKUP_H_
