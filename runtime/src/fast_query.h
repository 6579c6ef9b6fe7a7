// The specialized single-query kernels of a two-robot, one-pair table
// (and one for 3-4 robots whose pairs all have bitmaps, FastMulti),
// chosen once at open (SelectFastQuery) so ctab_query runs no layout,
// robot-count or bitmap test and no generic loop.
//
// What a kernel computes is what Table's portable path computes (same cell
// per axis, same fold, same bit), with fewer instructions:
//   - cell mapping: the same IEEE operations per axis, (p - min) * scale,
//     truncated, clamped to cells - 1 (common/grid.h AxisGrid::CellOf, the
//     builder's mapping), four axes per AVX2 instruction and two per SSE2;
//     the range test [min, max] (false for NaN) likewise, one branch;
//   - lookup index: the resolved bitmap's bit (pair_bitmap.h) or the 4D
//     directory's key code is
//     a sum over the six axes of that axis's cell deposited at its bit
//     positions, pdep(c_j, mask_j) (BMI2), instead of the spread tables'
//     six dependent loads. The masks are derived from the spread tables and
//     checked against them for every cell value of every axis at open, so
//     each term equals the table's term and the sum equals the table's sum;
//   - fold: with grid_y a power of two 2^b, "c1 >= grid_y / 2" is bit b-1
//     of c1 and top - c = c ^ (2^b - 1) for c < 2^b, so reflecting c1 and
//     c4 flips exactly the index bits of their masks: index ^= F (pdep is
//     bitwise, so it commutes with xor);
//   - bitmap bigger than L2: the block summary's state first, the bitmap
//     word only for a mixed block (kSummaryMinBitmapBytes).
// A table the kernels do not cover (two robots with more than one pair,
// more than 4 robots or 6 pairs, a pair without a bitmap (over budget;
// with two robots, a 4D pair without one takes the directory kernel), no
// nodes, a grid that is not a power of two, a CPU without AVX2 and BMI2)
// keeps the portable path.
//
// Thread safety: a FastPair is written once at open, read-only after.
#ifndef CTAB_RUNTIME_SRC_FAST_QUERY_H_
#define CTAB_RUNTIME_SRC_FAST_QUERY_H_

#include <cstddef>
#include <cstdint>

#include "runtime/src/table_view.h"

namespace ctab::rt {

// A query function: ctab_query's contract (CTAB_FREE, CTAB_COLLISION,
// CTAB_E_OUTSIDE, CTAB_E_INVALID; *pairs, if not null, the pair mask, 0 on
// errors); ctx is the FastPair SelectFastQuery filled (or, for the portable
// path, one whose owner is the Table).
using QueryFn = int (*)(const void* ctx, const double* tcp, uint64_t* pairs) noexcept;

struct FastMulti;

// Everything a kernel reads, in three cache lines (the first two: mapping).
struct alignas(64) FastPair {
  double min[8]{};  // lanes 0..5: the six axes (robot a x y z, robot b x y z)
  double max[8]{};
  double scale[8]{};
  uint32_t last[8]{};     // cells - 1
  uint64_t mask[6]{};     // pdep mask of axis j's (unfolded) cell into the index
  uint64_t fold_xor = 0;  // F: the index bits the fold flips
  // flip = (c1 >> fold_shift) & 1: b - 1 when folded; 31 when not (cells
  // are below 2^10, so bit 31 is never set and nothing flips).
  uint32_t fold_shift = 31;
  const uint64_t* bitmap = nullptr;  // bitmap kernel
  // Bitmap kernel with the block summary (PairView::summary): null if the
  // kernel reads the bitmap alone.
  const uint64_t* summary = nullptr;
  uint32_t summary_shift = 0;
  // 4D directory kernel (a 4D pair without a bitmap).
  const uint32_t* dir = nullptr;
  int dir_shift = 0;
  alignas(8) uint32_t split[2]{};  // 6D axes of the slice row and column
  uint32_t flip0 = 0, flip1 = 0;   // xor of row / column index on a fold flip
  const PairView* pair = nullptr;  // slice storage; the search for search entries
  // The Table this belongs to: the portable path's argument (its query
  // function gets this FastPair too, so every path takes one argument that
  // the caller computes without a load).
  const void* owner = nullptr;
  // The multi-pair kernel's data (FastMulti; owned by the Table), null for
  // the one-pair kernels.
  const FastMulti* multi = nullptr;
};

// The multi-pair kernel (3 or 4 robots, every pair with a resolved
// bitmap): every robot's cells mapped once, with the one-pair kernels'
// operations (four axes per AVX2 instruction; lanes beyond the robots'
// axes are masked off the query load and map to cell 0 of a [0, 0] box),
// then per pair its bitmap index (pdep masks and fold of that pair,
// derived and checked as for one pair) and bit. Pairs in table order, bit
// k of the mask for pair k, every pair answered. three_delta_line (3
// robots, 2 pairs of 1 MiB bitmaps), portable path -> this kernel,
// query_bench --benchmark_min_time=0.3, 02:16 UTC, load ~1, 4D and 6D
// tables: warm p50 69-72 -> 55 ns, p99.9 430-490 -> 416-421 ns, loop
// 54-58 -> 23 ns, batch 17-19 -> 46 M/s (exact check 1134 ns). With the
// pairs' summaries (the two bitmaps fill L2), two alternating rounds, 02:25
// UTC: warm p50 53-57 -> 27-28 ns, p99.9 406-412 -> 379-399, loop 4D
// 20.7-22.0 -> 25.5, 6D 20.7-22.3 -> 22.0-22.3 ns: the summaries are taken.
inline constexpr int kFastMultiMaxRobots = 4;
inline constexpr int kFastMultiMaxPairs = 6;  // every pair of 4 robots
struct alignas(64) FastMulti {
  double min[4 * kFastMultiMaxRobots]{};  // lane 3r + i: robot r's axis i; padding [0, 0]
  double max[4 * kFastMultiMaxRobots]{};
  double scale[4 * kFastMultiMaxRobots]{};
  uint32_t last[4 * kFastMultiMaxRobots]{};
  int axes = 0;  // 3 * robots
  int pairs = 0;
  struct Pair {
    uint64_t mask[6]{};  // as FastPair::mask, for the pair's 6D cell (a's 3 axes, b's 3)
    uint64_t fold_xor = 0;
    uint32_t fold_shift = 31;
    uint32_t a = 0, b = 1;  // robot indices
    const uint64_t* bitmap = nullptr;
    // The pair's block summary (PairView::summary), or null: the bitmap
    // alone (FastSummary: kAuto takes it when the table's bitmaps
    // together reach kSummaryMinBitmapBytes).
    const uint64_t* summary = nullptr;
    uint32_t summary_shift = 0;
  } pair[kFastMultiMaxPairs];
};

// Instruction sets of the kernels: none (the portable path) or AVX2 +
// BMI2. An AVX-512 mapping (one masked 512-bit load, compares into mask
// registers: 52 instructions a query instead of 70) was measured side by
// side and was no faster (two_delta 6D loop 5.8 vs 5.6 ns with the queries
// in L2, 9.4 vs 8.4 ns with them beyond it; 4D 10.0-10.5 vs 9.5-9.9 ns;
// 2026-12-14 22:43 UTC, load 2.8): not kept.
enum class FastIsa { kNone = 0, kAvx2 = 1, kBest = 2 };

// Whether a bitmap kernel reads the block summary (pair_bitmap.h) first.
// kAuto: for a bitmap bigger than kSummaryMinBitmapBytes. kOn / kOff: for
// tests of both kernels on every table.
enum class FastSummary { kAuto = 0, kOff = 1, kOn = 2 };

// A bitmap bigger than a core's L2 (2 MiB here) takes the summary (the
// multi-pair kernel: the table's bitmaps together, 2 MiB or more): its
// random words are L3 or DRAM accesses, the summary's L1 hits (blocks not
// mixed: 69-79 % of random queries on two_delta_fine 5D, 6D). A bitmap in
// L2 does not: the summary saves little there and its branch mispredicts
// on every mixed block. Measured side by side, one binary, the kernel
// chosen per run (query_bench --benchmark_min_time=0.3, two rounds,
// 2026-12-15 00:58 UTC, load ~1), warm p50 / loop ns, bitmap alone ->
// with summary:
//   two_delta_fine 6D (64 MiB)  57.7-59.2 / 12.0-12.2 -> 15.4 / 12.6-12.9
//   two_delta_fine 5D (64 MiB)  59.2-60.8 / 12.0-12.2 -> 16.2 / 14.5-14.7
//   two_delta 6D (1 MiB)        17.7 / 8.8-8.9 -> 15.4-18.5 / 10.3-10.5
//   two_delta 4D (1 MiB)        17.7 / 8.9 -> 16.2 / 12.0-12.1
// A branch-free variant (the bit read from the bitmap word or a constant
// word of the block's value) was slower in both (fine 6D p50 17.7, loop
// 13.4), and so was the summary in the batch call (fine 6D 127-131 ->
// 97 M/s: the batch is bound by instructions, not misses): neither kept.
// Nor a prefetch of the bitmap word beside the summary read (fine 4D, 5D,
// 6D warm p50 15.4-16.9 -> 24.6 ns, two rounds, 02:08 UTC: the timed
// region waits for the prefetch too).
inline constexpr uint64_t kSummaryMinBitmapBytes = uint64_t{2} << 20;

// Fills *f and returns the kernel for table v, or nullptr if no kernel
// covers it (the caller keeps the portable path). isa: kBest picks the
// best this CPU runs (BestFastIsa); the others ask for that kernel
// (nullptr if the CPU does not run it; kNone: as on a CPU without AVX2 or
// BMI2), for tests of each kernel and of the fallback. summary: see
// FastSummary (a pair without a summary gets the plain bitmap kernel).
// REQUIRES: v verified (ParseTable), its bitmaps and directories built.
// multi: where the multi-pair kernel's data goes (f->multi points to it);
// null: no multi-pair kernel.
QueryFn SelectFastQuery(const TableView& v, FastPair* f, FastIsa isa = FastIsa::kBest,
                        FastSummary summary = FastSummary::kAuto, FastMulti* multi = nullptr);

// ctab_query_batch for a table whose kernel is the bitmap one (f.bitmap
// set by SelectFastQuery): n queries of 6 doubles, results and pairs (may
// be null) as n single queries would give. REQUIRES: SelectFastQuery
// returned a kernel for f, f.bitmap != nullptr, results and tcp not null.
int FastBatchBitmap(const FastPair& f, size_t n, const double* tcp, int* results,
                    uint64_t* pairs) noexcept;

// True if fn is the multi-pair kernel (SelectFastQuery returned it).
bool IsFastMulti(QueryFn fn);

// The multi-pair kernel for a three-valued table's not-free cells: its
// answer and *pairs (the not-free pairs) as the kernel gives them, and on
// CTAB_COLLISION or CTAB_FREE every robot's cells in cells[0 .. 3 *
// robots) (AxisGrid::CellOf's cells, Table::CellsOf's: the kernel maps
// with the same operations), so the boundary pairs' exact check needs no
// second mapping. REQUIRES: IsFastMulti(the kernel SelectFastQuery
// returned for f); pairs and cells not null.
int FastMultiNotFree(const FastPair& f, const double* tcp, uint64_t* pairs,
                     uint32_t* cells) noexcept;

// The best kernel instruction set this CPU runs (checked once).
FastIsa BestFastIsa();
// True if this CPU runs any kernel (BestFastIsa() != kNone).
bool CpuRunsFastQuery();

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_FAST_QUERY_H_
