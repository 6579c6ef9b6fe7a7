// The runtime's view of a verified table file: pointers into the mapped
// bytes plus what open derived from them (grids, Morton spaces, the search
// directory). Built once by ParseTable (table_reader.cc); read-only after,
// so any number of threads may query one view concurrently.
#ifndef CTAB_RUNTIME_SRC_TABLE_VIEW_H_
#define CTAB_RUNTIME_SRC_TABLE_VIEW_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/grid.h"
#include "common/morton.h"
#include "common/format/table_content.h"
#include "common/format/table_format.h"
#include "runtime/src/huge_pages.h"

namespace ctab::rt {

struct RobotView {
  std::string name;
  std::array<double, 3> workspace_min{};
  std::array<double, 3> workspace_max{};
  std::array<AxisGrid, 3> axis;  // exactly AxisGrid(min, max, grid[i]) as the builder uses
};

struct SectionInfo {
  uint32_t kind = 0;
  uint32_t pair = 0;
  uint64_t offset = 0;
  uint64_t size = 0;
  uint64_t checksum = 0;
};

struct PairView {
  uint32_t robot_a = 0, robot_b = 1;
  int dims = 6;                  // key dimensions = layout (6, 5, 4)
  int split0 = -1, split1 = -1;  // 6D axes split off
  bool folded = false;
  uint32_t grid_y = 0;  // full y cell count, for the reflection
  std::array<uint32_t, 6> axis_cells{};
  std::array<int, 6> key_axes{};  // key axis i is 6D axis key_axes[i]
  MortonSpace space;
  // (1 << span_bits(l)) - 1 per level; levels are verified <= max_level.
  std::array<uint64_t, kMaxAxisBits + 1> span_mask{};

  uint32_t n = 0;  // nodes
  const uint64_t* codes = nullptr;
  const uint8_t* levels = nullptr;

  // Morton code of a (folded) cell = sum over the six 6D axes j of
  // spread[j][c[j]]: axis j's index with its bits moved to their places in
  // the key code (MortonSpace::Encode of that axis alone, so the normative
  // bit order stays in common/morton.h); all zeros for split axes. The
  // masks are disjoint, so the sum is the interleaving. Built at open;
  // spread_store owns the memory.
  std::array<const uint64_t*, 6> spread{};
  std::vector<uint64_t> spread_store;

  // Resolved search directory over the top bits of the code
  // (pair_directory.h: entry encoding; in memory only, built at open for
  // a pair without a bitmap: BuildDirectories; empty for the others).
  int dir_shift = 0;
  std::vector<uint32_t, HugePageAllocator<uint32_t>> dir;
  // Probes of the fixed-length branch-free search from a search entry's lo:
  // 2^search_steps exceeds the nodes starting in any search block.
  int search_steps = 0;
  // Probes of a search over the whole node array: 2^full_steps > n.
  int full_steps = 0;

  // Resolved bitmap of the pair (pair_bitmap.h: index, budget), built at
  // open, in memory only; empty when the pair has none (over budget,
  // memory short, no nodes): the query then uses the directory.
  std::vector<uint64_t, HugePageAllocator<uint64_t>> bitmap;
  uint32_t bitmap_cells_per_key = 0;  // 6D: 1; 5D: axis_cells[split0]; 4D: rows * cols
  // Block summary of the bitmap (pair_bitmap.h: BuildBitmapSummary), built
  // with it: block k = bitmap bits [k << summary_shift, (k + 1) <<
  // summary_shift), its state (kSummaryFree, kSummaryCollides,
  // kSummaryMixed) in bits 2(k mod 32) and up of summary[k / 32]. Empty if
  // the pair has no bitmap (or memory was short: the kernels then read the
  // bitmap alone).
  std::vector<uint64_t> summary;
  int summary_shift = 0;

  // 5D
  const uint32_t* interval_offsets = nullptr;
  const uint8_t* intervals = nullptr;
  int interval_width = 0;  // bytes per endpoint
  uint64_t interval_count = 0;
  // 4D. Slice ids [0, row_slice_count) are row-coded (version 2), the rest
  // bitmaps: slice id s >= row_slice_count is bitmap s - row_slice_count of
  // `slices` (version 1 files: row_slice_count = 0, every slice a bitmap).
  const uint8_t* slice_ids = nullptr;
  int slice_id_width = 0;
  const uint64_t* slices = nullptr;  // bitmap slices, words_per_slice words each
  uint64_t words_per_slice = 0;
  uint32_t slice_rows = 0, slice_cols = 0;
  uint64_t slice_count = 0;          // both kinds
  uint64_t row_slice_count = 0;
  // ROW_SLICES: the packed row fields (format::RowFieldBits), read by an
  // 8-byte load at the byte of a field's first bit (the section's guard
  // word keeps that load inside it). Null in version 1 tables
  // (row_slice_count = 0: never read).
  const uint8_t* row_slices = nullptr;
  int row_end_bits = 0;    // w
  int row_field_bits = 0;  // 2w
  uint32_t row_end_mask = 0;  // (1 << w) - 1
  // What a free 4D directory entry carries: slice 0's payload
  // (pair_directory.h), a valid address for the branch-free answer.
  uint32_t dir_free_payload = 0;

  uint64_t colliding_cells = 0;
  uint64_t cells_added_by_clustering = 0;
};

// The axes of a two-robot table laid out for the packed (two doubles per
// instruction) cell mapping of the query fast path: the same numbers as
// TableView::axes, so the same IEEE operations give the same cells.
struct alignas(16) PackedAxes6 {
  double min[6];
  double max[6];
  double scale[6];
  int32_t last[6];  // cells - 1
};

struct TableView {
  uint32_t format_version = 0;
  uint64_t required_features = 0;
  uint64_t optional_features = 0;
  std::string cell;
  std::string builder_version;
  std::array<uint32_t, 3> grid{};
  uint32_t threshold = 0;
  uint64_t config_hash = 0;
  uint64_t content_hash = 0;
  int64_t build_time_unix = 0;
  uint64_t file_size = 0;
  std::vector<RobotView> robots;
  // robots[r].axis[i] at axes[3 * r + i], contiguous for the query path.
  std::vector<AxisGrid> axes;
  PackedAxes6 packed{};  // two-robot tables only (axes.size() == 6)
  std::vector<PairView> pairs;
  std::vector<SectionInfo> sections;
  // Three-valued tables (version 3): pairs[k] holds the cells not proven
  // free, colliding[k] the subset proven colliding (same layout and fold;
  // its own bitmap or directory); a cell of pairs[k] outside colliding[k]
  // is a boundary cell, answered by the exact model in `model` (verified
  // at open to hash to config_hash). Empty for two-valued tables.
  bool three_valued = false;
  // CELL_BOUNDS (optional in version 3; common/model/cell_bounds.h):
  // robot r's boxes over its grid cell (i, j, k) are the
  // cell_bound_bodies[r] x 6 bytes at cell_bounds[r] +
  // ((i * grid_y + j) * grid_z + k) * cell_bound_bodies[r] * 6, pointing
  // into the mapped bytes. Empty if the table has none (the exact check
  // then tests every body pair).
  std::vector<const uint8_t*> cell_bounds;
  std::vector<int> cell_bound_bodies;
  std::array<double, 3> cell_bounds_origin{}, cell_bounds_step{};
  std::vector<PairView> colliding;
  CellModel model;
};

// Verifies `data` (size bytes, 64-byte aligned, kept alive by the caller for
// the life of *out) completely, per schemas/table_format.md "What the reader
// checks", and fills *out. Returns 0 or a CTAB_E_* code with *detail set.
// Never reads outside [data, data + size).
int ParseTable(const uint8_t* data, uint64_t size, TableView* out, std::string* detail);
// The same with bitmap_budget_bytes for the pairs' resolved bitmaps
// (BuildBitmaps) instead of kBitmapBudgetBytes (pair_bitmap.h): the pairs
// over it get a directory.
int ParseTable(const uint8_t* data, uint64_t size, TableView* out, std::string* detail,
               uint64_t bitmap_budget_bytes);

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_TABLE_VIEW_H_
