// The resolved bitmap of a pair (6D, 5D, 4D), built at open after verification
// (in memory only, not part of the file format): one bit per (folded) cell,
// so a query is ONE load, where the directory's search entries cost several
// dependent DRAM misses and a 5D hit two more (interval_offsets ->
// intervals). Bit index (BitmapIndex in pair_lookup.h):
//   6D: the key code (KeyCode): node k covers the contiguous bits
//       [codes[k], codes[k] + span_mask[level]], so building is range fills;
//   5D: key code * m + c[split0], m = axis_cells[split0] (the split axis's
//       cell count): a key's m cells are adjacent bits, so a node sets,
//       for each of its keys, the bits of its intervals (one OR of an m-bit
//       pattern for m <= 64). The format's grids are powers of two, so the
//       multiply is code << log2(m) in effect and costs no memory; written
//       as a multiply so the index stays exact (and the build's
//       word-straddling branch correct) for any count.
//   4D: key code * m + SliceBit (row * cols + col), m = rows * cols: a
//       node's slice, as m bits (one range per row, SlicePattern), ORed in
//       at each of its keys.
// 4D pairs take a bitmap like the others, within the budget. Until
// 2026-12-15 only 4D bitmaps up to 4 MiB were built: two_delta_fine 4D
// (2^19 keys x 1024 bits = 64 MiB) was no faster through its bitmap than
// through the directory (warm p50 61-64 vs 55-56 ns, 2026-12-14) while
// most of its random words were DRAM accesses. With the block summary
// (below) it is: directory kernel -> bitmap + summary, query_bench
// --benchmark_min_time=0.3, two rounds, 2026-12-15 01:00 UTC, load ~1,
// warm p50 50.8 -> 16.2 ns, p99.9 602-612 -> 502-508 ns, loop 18.6 ->
// 14.4 ns, batch 62 -> 145-146 M/s; the price, measured by ctab_open and
// /proc/self/status (5 runs each, alternating, 01:17 UTC): resident +62
// MiB (7.4 -> 69.4 MiB) and open 11-18 -> 54-237 ms (median 87).
//
// Memory: kBitmapBudgetBytes per table, all pairs together (pairs in file
// order take a bitmap while it fits what is left; only the others get a
// directory, BuildDirectories: up to 8 MiB in all). Shipped configs:
// two_delta_fine 6D (folded) 2^29 bits = 64 MiB, 5D 2^24 keys x 32 = 64
// MiB, 4D 2^19 keys x 1024 = 64 MiB; two_delta 6D, 5D and 4D 1 MiB each;
// plus each bitmap's summary (at most 32 KiB). The cell controller has a
// few hundred MB to spare at most: 64 MiB fits.
//
// Equivalence with the plain search (CellCollidesBySearch) is by
// construction from the sorted, disjoint, verified nodes and sorted,
// disjoint, in-range intervals, and is tested cell by cell
// (tests/runtime/bitmap_test.cc, with a negative control).
#ifndef CTAB_RUNTIME_SRC_PAIR_BITMAP_H_
#define CTAB_RUNTIME_SRC_PAIR_BITMAP_H_

#include <cstdint>

#include "runtime/src/table_view.h"

namespace ctab::rt {

// 64 MiB = 2^29 bits per table: exactly the two_delta_fine 6D, 5D and 4D
// bitmaps, the biggest of the shipped configs.
inline constexpr uint64_t kBitmapBudgetBytes = uint64_t{64} << 20;

// The bitmap's block summary (PairView::summary): two bits per block of
// 2^summary_shift bitmap bits, all clear, all set or mixed. A query whose
// block is not mixed has its answer in the summary and skips the bitmap:
// the summary is at most kSummaryMaxBytes, so it stays in L1/L2 where a
// 64 MiB bitmap (two_delta_fine, every layout) is a DRAM or L3 access.
// Exact by construction (a block's state is a function of its bits),
// checked block by block in tests/runtime/bitmap_test.cc.
// Random queries in uniform blocks, measured on the shipped tables
// (2026-12-15, a scan of each opened table's bitmap): two_delta_fine 6D
// 79 %, 5D 69 % and 4D 67 % at the 32 KiB summary's 4096-bit blocks
// (RealTableBitmapTest prints them); two_delta 6D 82 %, 5D 68 %, 4D 72 %
// at single words.
inline constexpr uint32_t kSummaryFree = 0;
inline constexpr uint32_t kSummaryCollides = 1;
inline constexpr uint32_t kSummaryMixed = 2;
// 32 KiB: 2^17 blocks, two thirds of a 48 KiB L1D.
inline constexpr uint64_t kSummaryMaxBytes = uint64_t{32} << 10;

// Builds p->summary and p->summary_shift from p->bitmap: the smallest
// blocks (at least one word, a power of two of words) whose summary fits
// kSummaryMaxBytes. Returns false (p->summary left empty) if p has no
// bitmap or memory is short.
bool BuildBitmapSummary(PairView* p) noexcept;

// The summary state of bitmap block k (REQUIRES: p.summary not empty,
// k < the block count).
inline uint32_t SummaryState(const uint64_t* summary, uint64_t k) noexcept {
  return static_cast<uint32_t>(summary[k >> 5] >> ((k & 31) << 1)) & 3;
}

// Bytes of p's bitmap (whole 64-bit words); 0 if it has no nodes (the
// query answers free before any lookup); ~0 if the size would pass 2^40
// bits (over any budget).
uint64_t BitmapBytesFor(const PairView& p);

// Frees p's bitmap and summary (capacity too, so data() is null: `bitmap
// = {}` would keep the memory) and leaves p as a pair without a bitmap.
void ReleaseBitmap(PairView* p) noexcept;

// Builds p->bitmap and p->bitmap_cells_per_key. Returns false (p->bitmap
// left empty: the query uses the directory) if the pair takes none or
// memory is short. REQUIRES: p verified (ParseTable's checks passed).
bool BuildPairBitmap(PairView* p) noexcept;

// Builds the bitmaps of a table's pairs, in order, while the sizes fit
// `budget` bytes in total. Returns the bytes used.
uint64_t BuildBitmaps(TableView* t, uint64_t budget) noexcept;

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_PAIR_BITMAP_H_
