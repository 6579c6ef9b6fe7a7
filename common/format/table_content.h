// TableContent: everything a table file holds, as plain in-memory values.
// The builder fills it and common/format/table_writer serializes it
// (schemas/table_format.md); the runtime reads the file in place and never
// builds one of these, but tests decode files back into it for round trips.
//
// Axis numbering of a pair's 6D configuration space (normative):
//   0, 1, 2 = robot a's TCP x, y, z cell index; 3, 4, 5 = robot b's.
// A layout keeps `dims` of the six axes in the quadtree key (in this order,
// skipping the split ones) and splits the other 6 - dims off:
//   6D: key = all six axes, payload = none (a node is colliding);
//   5D: key = five axes, payload = collision intervals along split[0];
//   4D: key = four axes, payload = a 2D slice over (split[0], split[1]).
#ifndef CTAB_COMMON_FORMAT_TABLE_CONTENT_H_
#define CTAB_COMMON_FORMAT_TABLE_CONTENT_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ctab {

enum class Layout : uint8_t { k6D = 6, k5D = 5, k4D = 4 };

inline int LayoutDims(Layout l) { return static_cast<int>(l); }

struct RobotInfo {
  std::string name;
  std::array<double, 3> workspace_min{};  // TCP box in the robot's base frame, metres
  std::array<double, 3> workspace_max{};
};

// One collision interval along the split axis: cells first..last inclusive.
struct CellInterval {
  uint16_t first = 0;
  uint16_t last = 0;
  bool operator==(const CellInterval&) const = default;
};

struct PairTable {
  uint32_t robot_a = 0;  // indices into TableContent::robots, robot_a < robot_b
  uint32_t robot_b = 1;
  Layout layout = Layout::k4D;
  std::array<uint8_t, 2> split{2, 5};  // 6D axes split off; unused entries ignored
  // Symmetry folding: when set, only cells with a.y index < n_y / 2 are
  // stored; a query with a.y index >= n_y / 2 is answered at the reflected
  // cell (a.y -> n_y - 1 - a.y, b.y -> n_y - 1 - b.y). axis_cells[1] is then
  // n_y / 2. See builder/encode/symmetry.h for when this is sound.
  bool folded = false;
  std::array<uint32_t, 6> axis_cells{};  // cells per 6D axis as stored

  // Quadtree nodes in the key space (MortonSpace over the key axes), sorted
  // by code, pairwise disjoint, condensed (no complete sibling set with
  // equal payloads remains). codes[k] is the node's smallest cell code.
  std::vector<uint64_t> codes;
  std::vector<uint8_t> levels;

  // 5D: node k's intervals are intervals[interval_offsets[k] ..
  // interval_offsets[k + 1]), sorted, disjoint, non-adjacent.
  std::vector<uint32_t> interval_offsets;  // codes.size() + 1 entries
  std::vector<CellInterval> intervals;

  // 4D: node k's slice is slice_of_node[k]; slice s is the bit array
  // slice_words[s * W .. (s + 1) * W) with W = ceil(rows * cols / 64) and
  // cell (r, c) at bit r * cols + c (bit i of word i / 64, LSB first).
  std::vector<uint32_t> slice_of_node;
  uint32_t slice_rows = 0;  // cells along split[0]
  uint32_t slice_cols = 0;  // cells along split[1]
  std::vector<uint64_t> slice_words;

  // Statistics kept in the file for `ctab info` and reports.
  uint64_t colliding_cells = 0;           // 6D cells marked colliding (as stored)
  uint64_t cells_added_by_clustering = 0; // 4D, threshold > 0: cells clustering added

  int key_dims() const { return LayoutDims(layout); }
  uint32_t slice_count() const;
};

// The exact model a three-valued table carries (its MODEL section,
// schemas/table_format.md): what docs/cell-model.md's exact check needs
// beyond the names, workspaces and grid that every table holds. Plain
// values here; common/model/table_model.h converts to and from CellConfig.
struct ModelTool {
  std::array<double, 3> center{};        // relative to the TCP, base frame axes
  std::array<double, 3> half_extents{};
};
struct ModelRobot {
  // Delta3 geometry (docs/cell-model.md Section 1), metres.
  double base_radius = 0, upper_arm = 0, lower_arm = 0, plate_radius = 0, lower_arm_width = 0,
         rod_radius = 0;
  std::vector<ModelTool> tools;
  std::array<double, 3> position{};  // mount: base frame origin in W
  double yaw = 0;                    // mount: radians about W's z axis
};
struct CellModel {
  std::vector<ModelRobot> robots;  // config order, as TableContent::robots
  bool pairs_auto = true;          // the config's `pairs: auto`
  // The config's explicit pair list when !pairs_auto (sorted, a < b); it
  // enters the config hash, which a reader recomputes from the model.
  std::vector<std::array<uint32_t, 2>> listed_pairs;
};

// Per-robot-cell bounds of the bodies (the optional CELL_BOUNDS section
// of a three-valued table, common/model/cell_bounds.h): robot r's box of
// body b over grid cell (i, j, k) is the 6 bytes at
// ((((i * grid_y + j) * grid_z + k) * bodies(r)) + b) * 6 of robots[r]:
// lo x, y, z, hi x, y, z, value q meaning origin[axis] + q * step[axis]
// (metres in W). Empty robots: the table has no such section.
struct CellBoundsContent {
  std::array<double, 3> origin{};
  std::array<double, 3> step{};
  std::vector<std::vector<uint8_t>> robots;
};

struct TableContent {
  std::string cell;
  std::vector<RobotInfo> robots;
  std::array<uint32_t, 3> grid{};  // cells per robot axis x, y, z
  uint64_t config_hash = 0;        // ConfigHash() of the config the table was built from
  std::string builder_version;     // e.g. "ctab 0.1.0"
  int64_t build_time_unix = 0;     // seconds; excluded from the content hash
  uint32_t threshold = 0;          // 4D clustering threshold t used
  std::vector<PairTable> pairs;    // in pair order: (0,1), (0,2), ... as built

  // Three-valued tables (format version 3): pairs[k] holds the cells that
  // are not proven free, colliding[k] (same layout, split and fold) the
  // subset proven colliding; the rest of pairs[k] is boundary, answered by
  // the exact model in `model`. Two-valued tables leave these empty.
  bool three_valued = false;
  std::vector<PairTable> colliding;
  CellModel model;
  CellBoundsContent cell_bounds;  // optional (three-valued tables only)
};

inline uint32_t PairTable::slice_count() const {
  if (slice_rows == 0 || slice_cols == 0) return 0;
  uint64_t w = (uint64_t{slice_rows} * slice_cols + 63) / 64;
  return static_cast<uint32_t>(slice_words.size() / w);
}

}  // namespace ctab

#endif  // CTAB_COMMON_FORMAT_TABLE_CONTENT_H_
