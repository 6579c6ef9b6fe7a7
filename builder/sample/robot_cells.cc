#include "builder/sample/robot_cells.h"

#include <omp.h>

#include "builder/sample/fast_sat.h"

namespace ctab {

namespace {

Aabb Padded(const Aabb& box) {
  Aabb out = box;
  out.lo.array() -= kCullPad;
  out.hi.array() += kCullPad;
  return out;
}

}  // namespace

void RobotCells::Allocate(const std::array<uint32_t, 3>& grid, int body_count) {
  grid_ = grid;
  body_count_ = body_count;
  const uint64_t n = cell_count();
  bodies_.resize(n * body_count_);
  body_aabbs_.resize(n * body_count_);
  cell_aabbs_.resize(n);
}

void RobotCells::SetCell(uint64_t c, const Obb* bodies_W) {
  const int nb = body_count_;
  Aabb cell;
  for (int k = 0; k < nb; ++k) {
    bodies_[c * nb + k] = bodies_W[k];
    const Aabb bk = Padded(BoundsOf(bodies_W[k]));
    body_aabbs_[c * nb + k] = bk;
    cell.Extend(bk);
  }
  cell_aabbs_[c] = cell;
}

RobotCells RobotCells::Compute(const DeltaRobot& robot, const std::array<uint32_t, 3>& grid,
                               const SweptOptions& options, int threads) {
  std::vector<RobotCells> all = ComputeAll({&robot}, grid, options, threads);
  return std::move(all[0]);
}

namespace {

// True if the swept bodies of `a` and `b` in their base frames are the same
// for every cell: SweptBodies_B reads only the geometry, the tools and (via
// GridCellBox) the workspace; e_i and t_i depend on the arm index only.
bool SameInBase(const RobotConfig& a, const RobotConfig& b) {
  const DeltaGeometry &ga = a.geometry, &gb = b.geometry;
  if (a.kind != b.kind || ga.base_radius != gb.base_radius || ga.upper_arm != gb.upper_arm ||
      ga.lower_arm != gb.lower_arm || ga.plate_radius != gb.plate_radius ||
      ga.lower_arm_width != gb.lower_arm_width || ga.rod_radius != gb.rod_radius ||
      a.workspace.min != b.workspace.min || a.workspace.max != b.workspace.max ||
      a.tools.size() != b.tools.size()) {
    return false;
  }
  for (size_t i = 0; i < a.tools.size(); ++i) {
    if (a.tools[i].center != b.tools[i].center ||
        a.tools[i].half_extents != b.tools[i].half_extents) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::vector<RobotCells> RobotCells::ComputeAll(const std::vector<const DeltaRobot*>& robots,
                                               const std::array<uint32_t, 3>& grid,
                                               const SweptOptions& options, int threads) {
  std::vector<RobotCells> out(robots.size());
  const int t = threads > 0 ? threads : omp_get_max_threads();
  std::vector<bool> done(robots.size(), false);
  for (size_t r = 0; r < robots.size(); ++r) {
    if (done[r]) continue;
    // The group of robots sharing r's base-frame bodies.
    std::vector<size_t> group;
    for (size_t s = r; s < robots.size(); ++s) {
      if (!done[s] && SameInBase(robots[r]->config(), robots[s]->config())) {
        group.push_back(s);
        done[s] = true;
      }
    }
    const DeltaRobot& robot = *robots[r];
    const int nb = robot.body_count();
    for (size_t s : group) out[s].Allocate(grid, nb);
    const int64_t count = static_cast<int64_t>(out[r].cell_count());
#pragma omp parallel for schedule(dynamic, 64) num_threads(t)
    for (int64_t c = 0; c < count; ++c) {
      const uint32_t z = static_cast<uint32_t>(c % grid[2]);
      const uint32_t y = static_cast<uint32_t>((c / grid[2]) % grid[1]);
      const uint32_t x = static_cast<uint32_t>(c / (uint64_t{grid[1]} * grid[2]));
      const TcpBox box = GridCellBox(robot.config(), grid, {x, y, z});
      BodySet set_B;
      SweptBodies_B(robot, box, options, &set_B);
      for (size_t s : group) {
        // Exactly SweptBodies' last step for robot s.
        std::array<Obb, kMaxBodies> bodies_W;
        for (int k = 0; k < nb; ++k) bodies_W[k] = robots[s]->ToWorld(set_B.body[k]);
        out[s].SetCell(static_cast<uint64_t>(c), bodies_W.data());
      }
    }
  }
  return out;
}

bool CellPairCollides(const RobotCells& a, uint64_t ca, const RobotCells& b, uint64_t cb,
                      int* hint) {
  if (!a.aabb(ca).Overlaps(b.aabb(cb))) return false;
  return AnyBodyPairOverlaps(a.bodies(ca), a.body_aabbs(ca), a.body_count(), b.bodies(cb),
                             b.body_aabbs(cb), b.body_count(), &b.aabb(cb), hint);
}

}  // namespace ctab
