// Stage 3: the fast sampler.
//
// Every layout is sampled in the pair's full 6D space (all six axes in the
// Morton key), where hierarchical culling works best: the recursion visits
// 6D nodes in Morton order and
//   - drops a node whose robot-a and robot-b block boxes cannot meet
//     (culling_pyramid.h), and drops children early by testing each robot's
//     child block against the other robot's whole block;
//   - fills a node whose every cell provably collides, by a witness point
//     strictly inside one body of every robot-a cell and one body of every
//     robot-b cell of the node (NodeFull6: projections onto the extreme
//     cells' bodies, then sweeps over every cell's body), without visiting
//     its cells;
//   - before visiting a node's children, narrows the body pairs to those
//     whose block boxes overlap (a mask passed down), so the cells below
//     test only those;
//   - tests single cells as CellPairCollides does (AABBs, then the SAT),
//     restricted to the mask; the 64 cells of a level-1 node as 8 robot-a
//     cells against the node's 8 robot-b cells at once (fast_sat_lanes.h:
//     the same bits, eight SATs per instruction with AVX-512);
//   - condenses on the way up: a node whose 2^child_bits children are all
//     uniform with the same payload is uniform itself, so memory grows with
//     the nodes stored, not with cells.
// For 5D and 4D, SampleNode samples the 6D nodes covering one key-space
// block (its key ranges times the full split ranges; first the whole block
// and, with split axes on both robots, each robot's block per split
// position against the other's whole block are tested), rasterises their
// colliding cells into the block's payload bit arrays (pair_space.h order)
// and condenses those in the layout's key space the same way.
//
// The result for a block is the canonical condensed node list of that
// block's subtree (condense.h); above the block level, condensation across
// blocks is done by CondenseSorted at merge.
// Thread safety: const methods may run concurrently on one PairSampler.
#ifndef CTAB_BUILDER_SAMPLE_SAMPLER_H_
#define CTAB_BUILDER_SAMPLE_SAMPLER_H_

#include <array>
#include <cstdint>
#include <vector>

#include "builder/sample/culling_pyramid.h"
#include "builder/sample/fast_sat_lanes.h"
#include "builder/sample/node_list.h"
#include "builder/sample/pair_space.h"
#include "builder/sample/robot_cells.h"

namespace ctab {

// Depth a witness point must have inside both boxes, metres: three orders
// above the SAT's epsilon (1e-12) and rounding, so a witnessed overlap is
// one the SAT reports too; negligible against body sizes (>= 1 cm).
inline constexpr double kWitnessMargin = 1e-9;

class PairSampler {
 public:
  // Keeps references to `space`, `a` and `b`: they must outlive the sampler.
  // `kernel`: the leaf kernel (fast_sat_lanes.h); every kernel gives the
  // same result, tests pick each. kScalar: no lanes, level-1 nodes cell by
  // cell (faster without SIMD). REQUIRES: LanesKernelSupported(kernel).
  // Memory: besides the pyramids, a structure-of-arrays copy of b's bodies
  // (as large as RobotCells' arrays for b: 18 MB at 32^3 with 3 bodies).
  PairSampler(const PairSpace& space, const RobotCells& a, const RobotCells& b,
              LanesKernel kernel = BestLanesKernel());

  const PairSpace& space() const { return space_; }

  // Appends the condensed nodes of the level-`level` node of space()'s key
  // whose smallest code is `code` to `out` (whose dict must have
  // space().payload_words() words). REQUIRES: code aligned to the level,
  // level <= key.max_level().
  void SampleNode(uint64_t code, int level, NodeList* out) const;

  // False if the key-space node's block boxes prove it free (for estimates).
  bool NodeMayCollide(uint64_t code, int level) const;

 private:
  struct Visit {
    bool uniform;
    uint32_t id;
  };
  struct Range {
    std::array<uint32_t, 3> lo, len;
  };
  // The 6D recursion (space6_, pyramid6_). idx = the node's lower corner.
  // hint[0]: body pair of the last cell hit, hint[1]: of the last block overlap.
  // allowed: the body pairs (fast_sat.h masks) not yet proven apart by the
  // block boxes of the node's ancestors.
  Visit Visit6(int level, uint64_t code, const uint32_t* idx, NodeList* out, int* hint,
               uint64_t allowed) const;
  bool CellHit(const uint32_t* idx, int* hint, uint64_t allowed) const;
  // Visit6's child loop for a level-1 node with 2 cells on every axis: the
  // same children, outputs and result, robot b's 8 cells tested in lanes.
  Visit VisitLeaves(uint64_t code, const uint32_t* idx, NodeList* out, int* hint,
                    uint64_t allowed) const;
  bool Overlaps6(int level, const uint32_t* idx, int* hint) const;
  bool NodeFull6(int level, const uint32_t* idx, int hint) const;
  Range SideRange6(int side, int level, const uint32_t* idx) const;
  void Sample6(uint64_t code, int level, NodeList* out, int* hint) const;
  // The key-space condensation of a rasterised block (5D, 4D).
  Visit VisitRaster(int level, uint64_t code, uint64_t block_code, const uint64_t* raster,
                    NodeList* out) const;

  const PairSpace& space_;
  PairSpace space6_;  // the same pair, all six axes in the key
  const RobotCells& a_;
  const RobotCells& b_;
  bool mask_pairs_;             // body pairs fit a 64-bit mask: narrow them per node
  CullingPyramid pyramid_[2];   // over space_'s key blocks (estimates)
  CullingPyramid pyramid6_[2];  // over space6_'s key blocks (sampling)
  // Robot b's cells per 2x2x2 block (block (x/2, y/2, z/2), lane
  // 4 (x % 2) + 2 (y % 2) + z % 2): bodies [block * nb + k] and cell AABBs
  // [block]. Empty (no lanes) with the scalar kernel or when a grid axis
  // has fewer than 2 cells.
  std::array<uint32_t, 3> lane_blocks_{};
  std::vector<ObbLanes> b_lanes_;
  std::vector<AabbLanes> b_cell_lanes_;
  AabbLanesFn aabb_lanes_;
  ObbLanesFn obb_lanes_;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_SAMPLER_H_
