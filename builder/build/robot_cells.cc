#include "builder/build/robot_cells.h"

#include <omp.h>

#include "builder/model/sat.h"

namespace ctab {

namespace {

Aabb Padded(const Aabb& box) {
  Aabb out = box;
  out.lo.array() -= kCullPad;
  out.hi.array() += kCullPad;
  return out;
}

}  // namespace

RobotCells RobotCells::Compute(const DeltaRobot& robot, const std::array<uint32_t, 3>& grid,
                               const SweptOptions& options, int threads) {
  RobotCells out;
  out.grid_ = grid;
  out.body_count_ = robot.body_count();
  const uint64_t n = out.cell_count();
  const int nb = out.body_count_;
  out.bodies_.resize(n * nb);
  out.body_aabbs_.resize(n * nb);
  out.cell_aabbs_.resize(n);
  const int t = threads > 0 ? threads : omp_get_max_threads();
  const int64_t count = static_cast<int64_t>(n);
#pragma omp parallel for schedule(dynamic, 64) num_threads(t)
  for (int64_t c = 0; c < count; ++c) {
    const uint32_t z = static_cast<uint32_t>(c % grid[2]);
    const uint32_t y = static_cast<uint32_t>((c / grid[2]) % grid[1]);
    const uint32_t x = static_cast<uint32_t>(c / (uint64_t{grid[1]} * grid[2]));
    const TcpBox box = GridCellBox(robot.config(), grid, {x, y, z});
    BodySet set;
    SweptBodies(robot, box, options, &set);
    Aabb cell;
    for (int k = 0; k < nb; ++k) {
      out.bodies_[c * nb + k] = set.body[k];
      const Aabb bk = Padded(BoundsOf(set.body[k]));
      out.body_aabbs_[c * nb + k] = bk;
      cell.Extend(bk);
    }
    out.cell_aabbs_[c] = cell;
  }
  return out;
}

bool CellPairCollides(const RobotCells& a, uint64_t ca, const RobotCells& b, uint64_t cb,
                      int* hint) {
  if (!a.aabb(ca).Overlaps(b.aabb(cb))) return false;
  const Aabb& union_b = b.aabb(cb);
  const Aabb* aa = a.body_aabbs(ca);
  const Aabb* ab = b.body_aabbs(cb);
  const Obb* oa = a.bodies(ca);
  const Obb* ob = b.bodies(cb);
  const int na = a.body_count();
  const int nb = b.body_count();
  if (hint != nullptr && *hint >= 0) {
    const int i = *hint / nb, j = *hint % nb;
    if (aa[i].Overlaps(ab[j]) && ObbOverlap(oa[i], ob[j])) return true;
  }
  for (int i = 0; i < na; ++i) {
    if (!aa[i].Overlaps(union_b)) continue;
    for (int j = 0; j < nb; ++j) {
      if (aa[i].Overlaps(ab[j]) && ObbOverlap(oa[i], ob[j])) {
        if (hint != nullptr) *hint = i * nb + j;
        return true;
      }
    }
  }
  return false;
}

}  // namespace ctab
