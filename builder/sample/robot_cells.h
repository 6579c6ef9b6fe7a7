// Stage 1 of the build: the cell-swept bodies of every grid cell of every
// robot, computed once and shared read-only by all later stages.
//
// For robot r and grid cell (i, j, k) (x, y, z indices) RobotCells holds the
// swept BodySet in W (SweptBodies over GridCellBox), each body's AABB and the
// cell's union AABB. The AABBs are grown by kCullPad so that a culling test
// on them can never reject a body pair the SAT would accept because of
// rounding in BoundsOf: culling is then strictly weaker than the SAT and the
// fast sampler marks exactly the cells the brute-force reference marks.
//
// Memory: cells * (bodies * (sizeof(Obb) + sizeof(Aabb)) + sizeof(Aabb)),
// about 0.7 KB per cell for four bodies (190 MB per robot at 64^3).
// Thread safety: immutable after construction; concurrent reads are safe.
#ifndef CTAB_BUILDER_SAMPLE_ROBOT_CELLS_H_
#define CTAB_BUILDER_SAMPLE_ROBOT_CELLS_H_

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/model/delta_robot.h"
#include "common/model/obb.h"
#include "builder/swept/swept_bodies.h"

namespace ctab {

// Growth of every culling AABB, metres. Bodies are O(1 m) and BoundsOf
// rounds by a few 1e-16 m; 1e-12 m covers it by four orders of magnitude
// while being far below kCellPad (1e-9 m), so culling stays tight.
inline constexpr double kCullPad = 1e-12;

class RobotCells {
 public:
  RobotCells() = default;

  const std::array<uint32_t, 3>& grid() const { return grid_; }
  int body_count() const { return body_count_; }
  uint64_t cell_count() const { return uint64_t{grid_[0]} * grid_[1] * grid_[2]; }

  // Linear index of cell (x, y, z). REQUIRES: indices < grid.
  uint64_t Index(uint32_t x, uint32_t y, uint32_t z) const {
    return (uint64_t{x} * grid_[1] + y) * grid_[2] + z;
  }
  // Body k of cell `c` (a linear index), its AABB, and the cell's union AABB.
  const Obb& body(uint64_t c, int k) const { return bodies_[c * body_count_ + k]; }
  const Obb* bodies(uint64_t c) const { return &bodies_[c * body_count_]; }
  const Aabb* body_aabbs(uint64_t c) const { return &body_aabbs_[c * body_count_]; }
  const Aabb& aabb(uint64_t c) const { return cell_aabbs_[c]; }

  // Computes every cell of `robot` with `threads` OpenMP threads (0 = all).
  static RobotCells Compute(const DeltaRobot& robot, const std::array<uint32_t, 3>& grid,
                            const SweptOptions& options, int threads);

  // The same as Compute for each robot of `robots` (result i for robots[i],
  // bit for bit what Compute returns), but robots whose bodies agree in the
  // base frame (same geometry, tools and workspace; the mount may differ)
  // share one computation of the swept bodies in B (SweptBodies_B), each
  // only mapping it to W: two_delta's two robots cost one.
  static std::vector<RobotCells> ComputeAll(const std::vector<const DeltaRobot*>& robots,
                                            const std::array<uint32_t, 3>& grid,
                                            const SweptOptions& options, int threads);

  // Reassembles cells computed elsewhere from their arrays, in the order the
  // accessors above read them (cell-major, then body): robot_cells_file.h
  // reads them back from the file another process wrote, so that workers do
  // not recompute them. No check beyond the sizes: the caller vouches that
  // they are what Compute returned (the file carries a checksum and the
  // config hash, grid and options they were computed for). Returns an empty
  // RobotCells (cell_count() 0 is impossible for a real grid) when a size
  // does not fit. NOTE for whoever adds a member to this class: the file
  // (robot_cells_file.cc) and this factory must carry it too.
  static RobotCells FromParts(const std::array<uint32_t, 3>& grid, int body_count,
                              std::vector<Obb> bodies, std::vector<Aabb> body_aabbs,
                              std::vector<Aabb> cell_aabbs) {
    RobotCells out;
    const uint64_t n = uint64_t{grid[0]} * grid[1] * grid[2];
    if (body_count < 0 || body_count > kMaxBodies ||
        bodies.size() != n * static_cast<uint64_t>(body_count) ||
        body_aabbs.size() != bodies.size() || cell_aabbs.size() != n) {
      return out;
    }
    out.grid_ = grid;
    out.body_count_ = body_count;
    out.bodies_ = std::move(bodies);
    out.body_aabbs_ = std::move(body_aabbs);
    out.cell_aabbs_ = std::move(cell_aabbs);
    return out;
  }

 private:
  std::array<uint32_t, 3> grid_{};
  int body_count_ = 0;
  std::vector<Obb> bodies_;
  std::vector<Aabb> body_aabbs_;
  std::vector<Aabb> cell_aabbs_;

  // Sizes the arrays for `grid` and body_count bodies.
  void Allocate(const std::array<uint32_t, 3>& grid, int body_count);
  // Fills cell c from its bodies in W.
  void SetCell(uint64_t c, const Obb* bodies_W);
};

// True if some swept body of cell ca of `a` overlaps some swept body of cell
// cb of `b`: union AABBs, then per body pair AABBs, then the SAT. Exactly
// the SAT's answer (the AABB tests only skip pairs the SAT would reject).
// `hint` (optional, per thread, initially -1) remembers the body pair that
// last proved a collision and is tried first: neighbouring cells usually
// collide through the same pair. It changes the cost, never the answer.
bool CellPairCollides(const RobotCells& a, uint64_t ca, const RobotCells& b, uint64_t cb,
                      int* hint = nullptr);

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_ROBOT_CELLS_H_
