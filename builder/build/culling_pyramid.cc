#include "builder/build/culling_pyramid.h"

#include <algorithm>

namespace ctab {

CullingPyramid::CullingPyramid(const PairSpace& space, int side, const RobotCells& cells) {
  std::array<uint32_t, 3> n{};
  for (int t = 0; t < 3; ++t) {
    const int axis = 3 * side + t;
    n[t] = space.axis_cells[axis];
    key_[t] = true;
    for (int i = 0; i < space.split_count; ++i) key_[t] = key_[t] && space.split[i] != axis;
  }
  const int top = space.key.max_level();
  levels_.resize(top + 1);
  // Level 0: one block per key-axis cell, spanning the split axes.
  Level& l0 = levels_[0];
  for (int t = 0; t < 3; ++t) l0.blocks[t] = key_[t] ? n[t] : 1u;
  l0.boxes.assign(uint64_t{l0.blocks[0]} * l0.blocks[1] * l0.blocks[2], Aabb());
  for (uint32_t x = 0; x < n[0]; ++x) {
    for (uint32_t y = 0; y < n[1]; ++y) {
      for (uint32_t z = 0; z < n[2]; ++z) {
        const std::array<uint32_t, 3> c{x, y, z};
        uint64_t i = 0;
        for (int t = 0; t < 3; ++t) i = i * l0.blocks[t] + (key_[t] ? c[t] : 0u);
        l0.boxes[i].Extend(cells.aabb(cells.Index(x, y, z)));
      }
    }
  }
  // Level l from level l - 1: halve the block count along key axes that
  // still have more than one block.
  for (int l = 1; l <= top; ++l) {
    const Level& prev = levels_[l - 1];
    Level& cur = levels_[l];
    std::array<uint32_t, 3> shrink{};
    for (int t = 0; t < 3; ++t) {
      shrink[t] = prev.blocks[t] > 1 ? 2u : 1u;
      cur.blocks[t] = prev.blocks[t] / shrink[t];
    }
    cur.boxes.assign(uint64_t{cur.blocks[0]} * cur.blocks[1] * cur.blocks[2], Aabb());
    for (uint32_t x = 0; x < prev.blocks[0]; ++x) {
      for (uint32_t y = 0; y < prev.blocks[1]; ++y) {
        for (uint32_t z = 0; z < prev.blocks[2]; ++z) {
          const uint64_t src = (uint64_t{x} * prev.blocks[1] + y) * prev.blocks[2] + z;
          const uint64_t dst =
              (uint64_t{x / shrink[0]} * cur.blocks[1] + y / shrink[1]) * cur.blocks[2] +
              z / shrink[2];
          cur.boxes[dst].Extend(prev.boxes[src]);
        }
      }
    }
  }
}

}  // namespace ctab
