// Stage 3a: per robot side of a pair, union AABBs of the cell blocks a
// key-space quadtree node covers, so culling a node costs two lookups.
//
// A level-l node covers, along each of the side's key axes, a dyadic range of
// min(2^l, n) cells, and along its split axes the full range. Level l of the
// pyramid holds one padded AABB (robot_cells.h) per such block; level 0 is a
// robot cell's AABB unioned over the split axes ("column" when one split axis
// belongs to this side).
// Memory: about 8/7 of the level-0 block count times sizeof(Aabb).
// Thread safety: immutable after Build; concurrent reads are safe.
#ifndef CTAB_BUILDER_BUILD_CULLING_PYRAMID_H_
#define CTAB_BUILDER_BUILD_CULLING_PYRAMID_H_

#include <array>
#include <cstdint>
#include <vector>

#include "builder/build/pair_space.h"
#include "builder/build/robot_cells.h"
#include "builder/model/obb.h"

namespace ctab {

class CullingPyramid {
 public:
  CullingPyramid() = default;
  // side 0 = robot a (6D axes 0..2), 1 = robot b (3..5).
  CullingPyramid(const PairSpace& space, int side, const RobotCells& cells);

  int levels() const { return static_cast<int>(levels_.size()); }
  // The block of cell (x, y, z) (stored indices; split axes ignored) at
  // `level`. REQUIRES: level < levels().
  const Aabb& At(int level, const std::array<uint32_t, 3>& cell) const {
    const Level& lv = levels_[level];
    uint64_t i = 0;
    for (int t = 0; t < 3; ++t) {
      const uint32_t b = key_[t] ? (cell[t] >> level) : 0u;
      i = i * lv.blocks[t] + b;
    }
    return lv.boxes[i];
  }

 private:
  struct Level {
    std::array<uint32_t, 3> blocks{};
    std::vector<Aabb> boxes;
  };
  std::array<bool, 3> key_{};
  std::vector<Level> levels_;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_BUILD_CULLING_PYRAMID_H_
