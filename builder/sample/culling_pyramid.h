// Stage 3a: per robot side of a pair, bounding boxes of the cell blocks a
// key-space quadtree node covers, so culling a node costs a few box tests.
//
// A level-l node covers, along each of the side's key axes, a dyadic range of
// min(2^l, n) cells, and along its split axes the full range. Level l of the
// pyramid holds, per such block and per body k, an OBB that contains body k
// of every cell of the block (oriented like the block's first cell's body,
// extents from the exact support function of the children's boxes, padded
// by kCullPad), and that OBB's AABB. The robot's union AABB would be useless
// here: a Delta robot's arms span most of its reach, so two neighbours'
// union boxes almost always overlap; per-body oriented boxes follow the
// slanted arms closely.
// Memory: about 8/7 of the level-0 block count times bodies times
// (sizeof(Obb) + sizeof(Aabb)).
// Thread safety: immutable after construction; concurrent reads are safe.
#ifndef CTAB_BUILDER_SAMPLE_CULLING_PYRAMID_H_
#define CTAB_BUILDER_SAMPLE_CULLING_PYRAMID_H_

#include <array>
#include <cstdint>
#include <vector>

#include "builder/sample/pair_space.h"
#include "builder/sample/robot_cells.h"
#include "common/model/obb.h"

namespace ctab {

class CullingPyramid {
 public:
  CullingPyramid() = default;
  // side 0 = robot a (6D axes 0..2), 1 = robot b (3..5).
  CullingPyramid(const PairSpace& space, int side, const RobotCells& cells);

  int levels() const { return static_cast<int>(levels_.size()); }
  int body_count() const { return body_count_; }
  // Block index of cell (x, y, z) (stored indices; split axes ignored) at
  // `level`. REQUIRES: level < levels().
  uint64_t Block(int level, const std::array<uint32_t, 3>& cell) const {
    const Level& lv = levels_[level];
    uint64_t i = 0;
    for (int t = 0; t < 3; ++t) i = i * lv.blocks[t] + (key_[t] ? (cell[t] >> level) : 0u);
    return i;
  }
  const Obb* obbs(int level, uint64_t block) const {
    return &levels_[level].obbs[block * body_count_];
  }
  const Aabb* aabbs(int level, uint64_t block) const {
    return &levels_[level].aabbs[block * body_count_];
  }

 private:
  struct Level {
    std::array<uint32_t, 3> blocks{};
    std::vector<Obb> obbs;    // block-major, body_count_ per block
    std::vector<Aabb> aabbs;  // the same, axis-aligned
  };
  std::array<bool, 3> key_{};
  int body_count_ = 0;
  std::vector<Level> levels_;
};

// True if some body pair's block boxes overlap (the node may collide).
// `hint` (optional, per thread, initially -1): the body pair found
// overlapping last, tried first; it changes the cost, never the answer.
// `allowed` (fast_sat.h): test only these body pairs.
bool BlocksMayCollide(const CullingPyramid& a, int level_a, uint64_t block_a,
                      const CullingPyramid& b, int level_b, uint64_t block_b, int* hint = nullptr,
                      uint64_t allowed = ~uint64_t{0});

// Every body pair (of `allowed`) whose block boxes overlap, as a mask
// (fast_sat.h). REQUIRES: a.body_count() * b.body_count() <= 64.
uint64_t BlockPairsMayCollide(const CullingPyramid& a, int level_a, uint64_t block_a,
                              const CullingPyramid& b, int level_b, uint64_t block_b,
                              uint64_t allowed);

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_CULLING_PYRAMID_H_
