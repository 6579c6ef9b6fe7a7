// The resolved bitmap of a pair (6D, 5D; 4D up to kBitmap4DMaxBytes), built at open after verification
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
//       node's slice, as m bits, ORed in at each of its keys. Only up to
//       kBitmap4DMaxBytes; bigger 4D pairs keep the directory + slices.
// A 4D bitmap for every size (two_delta_fine 4D 2^19 x 1024 bits = 64 MiB,
// built in 377 ms; two_delta 4D 1 MiB) was first measured with the
// portable query path (an uncommitted experiment, 0 mismatches in 10^6
// cells each; query_bench --benchmark_filter='Latency.*warm', 3
// alternating runs, 2026-12-14 21:28 UTC, load 1.3): warm p50/p99/p99.9
// ns, directory vs bitmap,
//   two_delta 4D       22 / 31-62 / 181-317     21-22 / 160-164 / 375-404
//   two_delta_fine 4D  55-56 / 237-312 / 455-490  61-64 / 352-362 / 489-556
// With the specialized kernels (fast_query.h) the small case changed: see
// kBitmap4DMaxBytes.
//
// Memory: kBitmapBudgetBytes per table, all pairs together (pairs in file
// order take a bitmap while it fits what is left; only the others get a
// directory, BuildDirectories: up to 8 MiB in all). Shipped configs:
// two_delta_fine 6D (folded) 2^29 bits = 64 MiB, 5D 2^24 keys x 32 = 64
// MiB; two_delta 6D and 5D 1 MiB each; plus each bitmap's summary (at
// most 32 KiB). The cell controller has a few hundred MB to spare at most:
// 64 MiB fits.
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

// 64 MiB = 2^29 bits per table: exactly the two_delta_fine 6D and 5D
// bitmaps, the biggest of the shipped configs.
inline constexpr uint64_t kBitmapBudgetBytes = uint64_t{64} << 20;

// The largest 4D bitmap built: a 4D table is chosen for being small, and
// its bitmap pays only while it is cache-sized (two_delta 4D: 1 MiB, in L2
// with room for the queries). The directory kernel makes two dependent
// loads (entry, then the slice's row field), the bitmap kernel one.
// Measured two_delta 4D, directory kernel vs bitmap kernel (query_bench
// --benchmark_min_time=0.3, 2026-12-14 22:46 UTC, load 1.5; before =
// eb35c18's portable path): warm p50 22.3 -> 17.7 ns, loop 11.9 -> 8.5 ns,
// but p99 30 -> 168 ns and p99.9 194 -> 366 ns (1 MiB of random lines
// instead of ~400 KB): p99.9 stays far below the 1 us target, the p50 and
// loop targets are what the issue asks to approach. two_delta_fine 4D (64
// MiB, the experiment above: no better) keeps the directory.
inline constexpr uint64_t kBitmap4DMaxBytes = uint64_t{4} << 20;

// The bitmap's block summary (PairView::summary): two bits per block of
// 2^summary_shift bitmap bits, all clear, all set or mixed. A query whose
// block is not mixed has its answer in the summary and skips the bitmap:
// the summary is at most kSummaryMaxBytes, so it stays in L1/L2 where a
// 64 MiB bitmap (two_delta_fine 5D, 6D) is a DRAM or L3 access. Exact by
// construction (a block's state is a function of its bits), checked block
// by block in tests/runtime/bitmap_test.cc.
// Random queries in uniform blocks, measured on the shipped tables
// (2026-12-15, a scan of each opened table's bitmap): two_delta_fine 6D
// 79 % and 5D 69 % at the 32 KiB summary's 4096-bit blocks; two_delta 6D
// 82 %, 5D 68 %, 4D 72 % at single words.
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

// Bytes of p's bitmap (whole 64-bit words), or 0 if it takes none (4D
// over kBitmap4DMaxBytes) or it has no nodes (the query answers free before any lookup).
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
