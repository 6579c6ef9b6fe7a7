#include "builder/sample/cell_bounds.h"

#include <omp.h>

#include <algorithm>
#include <vector>

#include "builder/config/reachability.h"
#include "builder/swept/swept_bodies.h"
#include "common/model/cell_bounds.h"
#include "common/model/delta_robot.h"

namespace ctab {
namespace {

// Limits of the per-cell reachability proof: a cell the proof cannot
// settle within them simply keeps every body (slower, never wrong).
constexpr double kReachMinEdge = 1e-6;
constexpr int kReachMaxBoxes = 512;

std::array<uint32_t, 3> CellIndex(uint64_t c, const std::array<uint32_t, 3>& grid) {
  return {static_cast<uint32_t>(c / (uint64_t{grid[1]} * grid[2])),
          static_cast<uint32_t>((c / grid[2]) % grid[1]), static_cast<uint32_t>(c % grid[2])};
}

// One robot's swept world AABBs per cell (bodies per cell, in body order)
// and which cells are proven reachable.
struct RobotBounds {
  int bodies = 0;
  std::vector<Aabb> boxes;
  std::vector<char> reachable;
};

RobotBounds Compute(const RobotConfig& config, const std::array<uint32_t, 3>& grid, int threads) {
  const DeltaRobot robot(config);
  RobotBounds out;
  out.bodies = robot.body_count();
  const uint64_t n = uint64_t{grid[0]} * grid[1] * grid[2];
  out.boxes.resize(n * out.bodies);
  out.reachable.assign(n, 0);
  SweptOptions options;
  options.subdivisions = kCellBoundsSubdivisions;
  const int t = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 64) num_threads(t)
  for (int64_t c = 0; c < static_cast<int64_t>(n); ++c) {
    const std::array<uint32_t, 3> idx = CellIndex(c, grid);
    std::array<Aabb, kMaxBodies> b;
    int count = 0;
    // GridCellBox contains every TCP AxisGrid::CellOf maps to the cell;
    // SweptBounds contains every body the model computes at those TCPs
    // (swept_bodies.cc, steps (1) to (7)).
    SweptBounds(robot, GridCellBox(config, grid, idx), options, &b, &count);
    for (int k = 0; k < count && k < out.bodies; ++k) out.boxes[c * out.bodies + k] = b[k];
    out.reachable[c] = CellProvenReachable(config, grid, idx);
  }
  return out;
}

}  // namespace

bool CellProvenReachable(const RobotConfig& robot, const std::array<uint32_t, 3>& grid,
                         const std::array<uint32_t, 3>& cell) {
  const TcpBox box = GridCellBox(robot, grid, cell);
  const std::array<double, 3> lo = {box.lo.x(), box.lo.y(), box.lo.z()};
  const std::array<double, 3> hi = {box.hi.x(), box.hi.y(), box.hi.z()};
  return ProveBoxReachable(robot.geometry, lo, hi, kReachMinEdge, kReachMaxBoxes).outcome ==
         BoxReach::Outcome::kReachable;
}

CellBoundsContent ComputeCellBounds(const CellConfig& config, int threads) {
  std::vector<RobotBounds> robots;
  for (const RobotConfig& r : config.robots) robots.push_back(Compute(r, config.grid, threads));
  // One grid per world axis over every box of every robot (reachable
  // cells only: the others store the whole grid).
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  const uint64_t n = uint64_t{config.grid[0]} * config.grid[1] * config.grid[2];
  for (const RobotBounds& r : robots) {
    for (uint64_t c = 0; c < n; ++c) {
      if (!r.reachable[c]) continue;
      for (int k = 0; k < r.bodies; ++k) {
        const Aabb& b = r.boxes[c * r.bodies + k];
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], b.lo[a]);
          hi[a] = std::max(hi[a], b.hi[a]);
        }
      }
    }
  }
  CellBoundsContent out;
  BoundAxis axis[3];
  for (int a = 0; a < 3; ++a) {
    if (lo[a] > hi[a]) lo[a] = hi[a] = 0;  // no reachable cell at all
    axis[a] = BoundAxisOver(lo[a], hi[a]);
    out.origin[a] = axis[a].origin;
    out.step[a] = axis[a].step;
  }
  for (const RobotBounds& r : robots) {
    std::vector<uint8_t> bytes(n * r.bodies * kCellBoundBytes);
    for (uint64_t c = 0; c < n; ++c) {
      for (int k = 0; k < r.bodies; ++k) {
        uint8_t* q = &bytes[(c * r.bodies + k) * kCellBoundBytes];
        const Aabb& b = r.boxes[c * r.bodies + k];
        for (int a = 0; a < 3; ++a) {
          q[a] = r.reachable[c] ? QuantizeLo(b.lo[a], axis[a]) : 0;
          q[3 + a] = r.reachable[c] ? QuantizeHi(b.hi[a], axis[a]) : kCellBoundMax;
        }
      }
    }
    out.robots.push_back(std::move(bytes));
  }
  return out;
}

}  // namespace ctab
