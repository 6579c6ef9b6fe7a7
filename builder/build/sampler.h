// Stage 3: the fast sampler. Visits a pair's key space recursively in Morton
// order, culls whole nodes whose robot-a and robot-b block AABBs
// (culling_pyramid.h) are disjoint, computes each remaining key cell's
// payload (pair_space.h) with CellPairCollides, and condenses on the way up:
// nodes whose every 6D cell provably collides are filled without visiting
// their cells (a witness point inside one body of every robot-a cell and one
// body of every robot-b cell of the node, see NodeFull), and
// a node whose 2^child_bits children are all uniform with the same payload
// is uniform itself and is stored (if not free) only by its ancestors'
// decision. Memory therefore grows with the nodes stored, not with cells.
//
// The result for a block is the canonical condensed node list of that
// block's subtree (condense.h states the canonical form); above the block
// level, condensation across blocks is done by CondenseSorted at merge.
// Thread safety: const methods may run concurrently on one PairSampler.
#ifndef CTAB_BUILDER_BUILD_SAMPLER_H_
#define CTAB_BUILDER_BUILD_SAMPLER_H_

#include <array>
#include <cstdint>

#include "builder/build/culling_pyramid.h"
#include "builder/build/node_list.h"
#include "builder/build/pair_space.h"
#include "builder/build/robot_cells.h"

namespace ctab {

// Depth a witness point must have inside both boxes, metres: three orders
// above the SAT's epsilon (1e-12) and rounding, so a witnessed overlap is
// one the SAT reports too; negligible against body sizes (>= 1 cm).
inline constexpr double kWitnessMargin = 1e-9;

class PairSampler {
 public:
  // Keeps references to `space`, `a` and `b`: they must outlive the sampler.
  PairSampler(const PairSpace& space, const RobotCells& a, const RobotCells& b);

  const PairSpace& space() const { return space_; }
  const CullingPyramid& pyramid(int side) const { return pyramid_[side]; }

  // Appends the condensed nodes of the level-`level` node whose smallest
  // code is `code` to `out` (whose dict must have space().payload_words()
  // words). REQUIRES: code aligned to the level, level <= key.max_level().
  void SampleNode(uint64_t code, int level, NodeList* out) const;

  // True if the node's two block AABBs overlap (it may hold collisions).
  bool NodeMayCollide(uint64_t code, int level) const;

  // True if every 6D cell of the node collides, proven by a witness point
  // strictly inside (by kWitnessMargin) body i of every robot-a cell and
  // body j of every robot-b cell of the node, for some body pair (i, j). A
  // false return proves nothing. Exact SAT semantics: such boxes overlap, so
  // the SAT (and the brute-force reference) says so too.
  bool NodeFull(int level, const uint32_t* key_index) const;

  // Payload of the key cell with key indices `key_index` into `words`
  // (payload_words() words), without culling above the cell.
  void CellPayload(const uint32_t* key_index, uint64_t* words, int* hint = nullptr) const;

 private:
  struct Visit {
    bool uniform;
    uint32_t id;
  };
  Visit VisitNode(int level, uint64_t code, const uint32_t* key_index, NodeList* out,
                  uint64_t* scratch, int* hint) const;
  bool Overlaps(int level, const uint32_t* key_index) const;
  bool RowMayCollide(int side0, const uint32_t* c6) const;
  bool Collides(const uint32_t* c6, int* hint) const {
    return CellPairCollides(a_, a_.Index(c6[0], c6[1], c6[2]), b_, b_.Index(c6[3], c6[4], c6[5]),
                            hint);
  }

  struct Range {
    std::array<uint32_t, 3> lo, len;
  };
  Range SideRange(int side, int level, const uint32_t* c6) const;

  const PairSpace& space_;
  const RobotCells& a_;
  const RobotCells& b_;
  CullingPyramid pyramid_[2];
};

}  // namespace ctab

#endif  // CTAB_BUILDER_BUILD_SAMPLER_H_
