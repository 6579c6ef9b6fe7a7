#include "runtime/src/pair_bitmap.h"

#include <algorithm>
#include <cstring>
#include <new>
#include <vector>

#include "runtime/src/pair_lookup.h"

namespace ctab::rt {
namespace {

uint64_t CellsPerKey(const PairView& p) {
  if (p.dims == 6) return 1;
  if (p.dims == 5) return p.axis_cells[p.split0];
  return uint64_t{p.axis_cells[p.split0]} * p.axis_cells[p.split1];  // 4D: rows * cols
}

// ORs the m-bit pattern (m <= 64) into w at bit pos.
void OrPattern(uint64_t* w, uint64_t pos, uint64_t pattern, uint64_t m) {
  const uint64_t s = pos & 63;
  w[pos >> 6] |= pattern << s;
  if (s + m > 64) w[(pos >> 6) + 1] |= pattern >> (64 - s);
}

// Sets bits [lo, hi] (inclusive) of w.
void SetRange(uint64_t* w, uint64_t lo, uint64_t hi) {
  const uint64_t a = lo >> 6, b = hi >> 6;
  const uint64_t lo_mask = ~uint64_t{0} << (lo & 63);
  const uint64_t hi_mask = ~uint64_t{0} >> (63 - (hi & 63));
  if (a == b) {
    w[a] |= lo_mask & hi_mask;
    return;
  }
  w[a] |= lo_mask;
  std::fill(w + a + 1, w + b, ~uint64_t{0});
  w[b] |= hi_mask;
}

// Fills out ((m + 63) / 64 words, m = rows * cols) with 4D slice id's
// cells as bits, bit SliceBit = row * cols + col: exactly the cells (r, col),
// r < rows, col < cols, that SliceHolds (the reference lookup) holds. A
// row-coded slice is one range per row, [lo, min(hi, cols - 1)] (the
// empty code (1, 0) and any lo > hi hold nothing); a bitmap slice is its
// words, cut to m bits. One range per row instead of rows * cols
// SliceHolds calls: two_delta_fine 4D, 167,960 nodes of 32 x 32 cells.
void SlicePattern(const PairView& p, uint64_t id, uint64_t m, std::vector<uint64_t>* out) {
  std::fill(out->begin(), out->end(), 0);
  uint64_t* w = out->data();
  if (id < p.row_slice_count) {
    for (uint32_t r = 0; r < p.slice_rows; ++r) {
      const uint64_t pos = (id * p.slice_rows + r) * static_cast<uint64_t>(p.row_field_bits);
      uint64_t v;
      std::memcpy(&v, p.row_slices + pos / 8, 8);  // as RowSliceHolds (the guard word)
      v >>= pos % 8;
      const uint32_t lo = static_cast<uint32_t>(v) & p.row_end_mask;
      const uint32_t hi =
          std::min(static_cast<uint32_t>(v >> p.row_end_bits) & p.row_end_mask, p.slice_cols - 1);
      if (lo <= hi) SetRange(w, uint64_t{r} * p.slice_cols + lo, uint64_t{r} * p.slice_cols + hi);
    }
    return;
  }
  const uint64_t* src = p.slices + (id - p.row_slice_count) * p.words_per_slice;
  const size_t words = out->size();
  std::copy(src, src + words, w);
  if (m % 64 != 0) w[words - 1] &= ~uint64_t{0} >> (64 - m % 64);
}

}  // namespace

uint64_t BitmapBytesFor(const PairView& p) {
  const uint64_t m = CellsPerKey(p);
  if (m == 0 || p.n == 0) return 0;
  const int total = p.space.total_bits();
  // Beyond 2^40 bits the product could overflow; far over any budget.
  if (total > 40) return ~uint64_t{0};
  const uint64_t bits = (uint64_t{1} << total) * m;
  return (bits + 63) / 64 * 8;
}

void ReleaseBitmap(PairView* p) noexcept {
  std::vector<uint64_t, HugePageAllocator<uint64_t>>().swap(p->bitmap);
  std::vector<uint64_t>().swap(p->summary);
  p->summary_shift = 0;
  p->bitmap_cells_per_key = 0;
}

bool BuildPairBitmap(PairView* p) noexcept {
  const uint64_t bytes = BitmapBytesFor(*p);
  if (bytes == 0 || bytes == ~uint64_t{0}) return false;
  const uint64_t m = CellsPerKey(*p);
  const uint64_t last_key = (uint64_t{1} << p->space.total_bits()) - 1;
  try {
    // At least kHugePageMin of capacity, so even a 1 MiB bitmap (two_delta)
    // gets a huge page (HugePageAllocator) and a query no TLB miss.
    p->bitmap.reserve(std::max<uint64_t>(bytes, kHugePageMin) / 8);
    p->bitmap.assign(bytes / 8, 0);
  } catch (const std::bad_alloc&) {
    ReleaseBitmap(p);
    return false;
  }
  uint64_t* w = p->bitmap.data();
  std::vector<uint64_t> slice;  // 4D: one node's slice pattern
  try {
    if (p->dims == 4) slice.assign((m + 63) / 64, 0);
  } catch (const std::bad_alloc&) {
    ReleaseBitmap(p);
    return false;
  }
  for (uint64_t k = 0; k < p->n; ++k) {
    // The keys the plain search finds node k for: code - codes[k] <=
    // span_mask (FindNode); clipped to the key space (verified anyway).
    const uint64_t first = p->codes[k];
    const uint64_t last = std::min(first + p->span_mask[p->levels[k]], last_key);
    if (p->dims == 6) {
      SetRange(w, first, last);
      continue;
    }
    if (p->dims == 4) {
      // The node's slice as rows * cols bits (SlicePattern), then that
      // pattern at key * m for each of its keys.
      SlicePattern(*p, SliceIdOf(*p, k), m, &slice);
      for (uint64_t key = first; key <= last; ++key) {
        if (m % 64 == 0) {
          uint64_t* dst = w + key * m / 64;
          for (size_t i = 0; i < slice.size(); ++i) dst[i] |= slice[i];
        } else if (m < 64) {
          OrPattern(w, key * m, slice[0], m);
        } else {
          for (uint64_t b = 0; b < m; ++b) {
            if ((slice[b >> 6] >> (b & 63)) & 1) SetRange(w, key * m + b, key * m + b);
          }
        }
      }
      continue;
    }
    // 5D: the node's intervals, sorted, disjoint, hi < m (verified), so a
    // split cell is held iff it lies in one (IntervalsHold).
    const uint32_t b = p->interval_offsets[k], e = p->interval_offsets[k + 1];
    if (e == b) continue;
    if (e == b + 1 && IntervalEnd(*p, b, 0) == 0 && IntervalEnd(*p, b, 1) + 1 == m) {
      SetRange(w, first * m, (last + 1) * m - 1);  // every split cell of every key
      continue;
    }
    if (m <= 64) {
      uint64_t pattern = 0;  // bit v: split cell v is held
      for (uint32_t j = b; j < e; ++j) {
        const uint32_t lo = IntervalEnd(*p, j, 0), hi = IntervalEnd(*p, j, 1);
        pattern |= (~uint64_t{0} >> (63 - hi)) & (~uint64_t{0} << lo);
      }
      for (uint64_t key = first; key <= last; ++key) OrPattern(w, key * m, pattern, m);
      continue;
    }
    for (uint64_t key = first; key <= last; ++key) {
      for (uint32_t j = b; j < e; ++j) {
        SetRange(w, key * m + IntervalEnd(*p, j, 0), key * m + IntervalEnd(*p, j, 1));
      }
    }
  }
  p->bitmap_cells_per_key = static_cast<uint32_t>(m);
  return true;
}

bool BuildBitmapSummary(PairView* p) noexcept {
  std::vector<uint64_t>().swap(p->summary);
  p->summary_shift = 0;
  const uint64_t words = p->bitmap.size();
  if (words == 0) return false;
  int shift_words = 0;  // log2 of the words per block
  while (((words + (uint64_t{1} << shift_words) - 1) >> shift_words) > kSummaryMaxBytes * 4) {
    ++shift_words;
  }
  const uint64_t per_block = uint64_t{1} << shift_words;
  const uint64_t blocks = (words + per_block - 1) / per_block;
  try {
    p->summary.assign((blocks + 31) / 32, 0);
  } catch (const std::bad_alloc&) {
    std::vector<uint64_t>().swap(p->summary);
    return false;
  }
  const uint64_t* w = p->bitmap.data();
  for (uint64_t k = 0; k < blocks; ++k) {
    // The last block may be short: its missing words are beyond every
    // index the query computes (the bitmap holds every cell's bit).
    const uint64_t b = k * per_block, e = std::min(b + per_block, words);
    bool clear = true, set = true;
    for (uint64_t i = b; i < e; ++i) {
      clear &= w[i] == 0;
      set &= w[i] == ~uint64_t{0};
    }
    const uint64_t state = clear ? kSummaryFree : set ? kSummaryCollides : kSummaryMixed;
    p->summary[k >> 5] |= state << ((k & 31) << 1);
  }
  p->summary_shift = shift_words + 6;
  return true;
}

uint64_t BuildBitmaps(TableView* t, uint64_t budget) noexcept {
  uint64_t used = 0;
  for (PairView& p : t->pairs) {
    const uint64_t bytes = BitmapBytesFor(p);
    if (bytes == 0 || bytes > budget - used) continue;
    if (BuildPairBitmap(&p)) {
      used += bytes;
      BuildBitmapSummary(&p);  // without it the kernels read the bitmap alone
    }
  }
  return used;
}

}  // namespace ctab::rt
