// Stage 3b of a three-valued build: which of a pair's not-free cells are
// proven colliding.
//
// The not-free set (the cells whose swept bodies overlap, as sampled and
// encoded, clustering included) is decided first and stays as it is. A
// 6D cell of it is colliding when some core (core_bodies.h) of robot a's
// cell overlaps some core of robot b's cell: then every configuration of
// the cell collides in the exact model. Cores lie inside bodies, bodies
// inside swept bodies, so the colliding cells are a subset of the cells
// whose swept bodies overlap: only not-free cells need the core test, and
// a cell whose robot cells have no core at all costs one comparison.
//
// Invariant: the result holds only cells of `not_free`, and only cells
// proven so; for a folded pair a stored cell also needs its mirrored
// cell proven (it answers for both), so no
// symmetry argument is needed for the colliding set.
// Thread safety: RobotCores is immutable after Compute.
#ifndef CTAB_BUILDER_SAMPLE_COLLIDING_CELLS_H_
#define CTAB_BUILDER_SAMPLE_COLLIDING_CELLS_H_

#include <array>
#include <cstdint>
#include <vector>

#include "builder/sample/pair_space.h"
#include "builder/swept/moving_bodies.h"
#include "common/format/table_content.h"
#include "common/model/delta_robot.h"
#include "common/model/obb.h"

namespace ctab {

// The cores of every grid cell of one robot (CoreBodies over GridCellBox),
// with each core's AABB (grown by kCullPad, so the AABB test only skips
// pairs the SAT would reject) and the cell's union AABB; and its moving
// bodies (MovingBodies over the same box).
class RobotCores {
 public:
  static RobotCores Compute(const DeltaRobot& robot, const std::array<uint32_t, 3>& grid,
                            int threads);

  const std::array<uint32_t, 3>& grid() const { return grid_; }
  uint64_t Index(uint32_t x, uint32_t y, uint32_t z) const {
    return (uint64_t{x} * grid_[1] + y) * grid_[2] + z;
  }
  int count(uint64_t c) const { return static_cast<int>(begin_[c + 1] - begin_[c]); }
  const Obb* cores(uint64_t c) const { return &cores_[begin_[c]]; }
  const Aabb* core_aabbs(uint64_t c) const { return &core_aabbs_[begin_[c]]; }
  const Aabb& aabb(uint64_t c) const { return cell_aabbs_[c]; }
  uint64_t total_cores() const { return cores_.size(); }
  const MovingBodySet& moving(uint64_t c) const { return moving_[c]; }

 private:
  std::array<uint32_t, 3> grid_{};
  std::vector<uint64_t> begin_;  // cell c's cores are [begin_[c], begin_[c + 1])
  std::vector<Obb> cores_;
  std::vector<Aabb> core_aabbs_;
  std::vector<Aabb> cell_aabbs_;
  std::vector<MovingBodySet> moving_;
};

// True if some core of cell ca of `a` overlaps (ObbOverlap) some core of
// cell cb of `b`: union AABBs, then per core pair AABBs, then the SAT.
bool CoresCollide(const RobotCores& a, uint64_t ca, const RobotCores& b, uint64_t cb);

// True if some moving body of cell ca of `a` and some of cell cb of `b`
// overlap everywhere (OverlapEverywhere).
bool MovingBodiesCollide(const RobotCores& a, uint64_t ca, const RobotCores& b, uint64_t cb);

// CoresCollide or MovingBodiesCollide: every configuration of the 6D cell
// (ca, cb) collides in the exact model.
bool CellCollidesEverywhere(const RobotCores& a, uint64_t ca, const RobotCores& b, uint64_t cb);

// The colliding cells of `not_free` (pair table of `space`, any layout,
// folded or not), as sorted Linear6 indices over space.axis_cells.
// `threads` OpenMP threads over the table's nodes (0 = all).
std::vector<uint64_t> CollidingCells(const PairSpace& space, const PairTable& not_free,
                                     const RobotCores& a, const RobotCores& b, int threads);

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_COLLIDING_CELLS_H_
