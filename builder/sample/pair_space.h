// Stage 2 of the build: a pair's 6D space and how the layout cuts it.
//
// Axes 0..2 are robot a's x, y, z cells, 3..5 robot b's (common/
// table_content.h). The key axes are the six minus the split ones, in
// increasing order; the key space is a MortonSpace over them with
// log2(cells) bits each (common/morton.h gives the bit order). A key cell
// carries a payload of payload_bits() bits:
//   6D: 1 bit (colliding);
//   5D: bit i = split cell i along split[0];
//   4D: bit r * cols + c, r along split[0] (rows), c along split[1] (cols),
//       which is exactly the slice bit order of PairTable.
// With symmetry folding the stored space has a.y in [0, n_y / 2), so
// axis_cells[1] = n_y / 2; robot cells keep their original indices.
#ifndef CTAB_BUILDER_SAMPLE_PAIR_SPACE_H_
#define CTAB_BUILDER_SAMPLE_PAIR_SPACE_H_

#include <array>
#include <cstdint>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/morton.h"
#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

struct PairSpace {
  uint32_t robot_a = 0;
  uint32_t robot_b = 1;
  Layout layout = Layout::k4D;
  int split_count = 0;             // 6 - key dims
  std::array<int, 2> split{0, 0};  // 6D axes split off (first split_count used)
  bool folded = false;
  std::array<uint32_t, 6> axis_cells{};  // stored cells per 6D axis
  int key_count = 6;
  std::array<int, 6> key_axes{};  // 6D axis of key axis j
  MortonSpace key;

  uint32_t rows() const { return split_count >= 1 ? axis_cells[split[0]] : 1; }
  uint32_t cols() const { return split_count >= 2 ? axis_cells[split[1]] : 1; }
  uint32_t payload_bits() const { return rows() * cols(); }
  uint32_t payload_words() const { return (payload_bits() + 63) / 64; }
};

// The split axes a layout uses: `requested` if not empty, else the default
// (6D: none, 5D: {5}, 4D: {2, 5}). InvalidArgument if the count does not
// match the layout, an axis is outside 0..5 or repeated.
Result<std::vector<int>> ResolveSplitAxes(Layout layout, const std::vector<int>& requested);

// The pair's space. REQUIRES: grid counts powers of two >= 2, split valid
// (ResolveSplitAxes).
PairSpace MakePairSpace(uint32_t robot_a, uint32_t robot_b, Layout layout,
                        const std::vector<int>& split, bool folded,
                        const std::array<uint32_t, 3>& grid);

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_PAIR_SPACE_H_
