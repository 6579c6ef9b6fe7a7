#include "builder/swept/pair_plan.h"

#include <algorithm>
#include <array>

#include "builder/swept/swept_bodies.h"
#include "common/grid.h"

namespace ctab {
namespace {

// The reach envelope is the union over a coarse grid of sub-boxes of the
// workspace: 4 per axis, each with 2^3 sub-boxes, costs ~1 ms per robot.
// On three_delta_line it drops pair (a, c) from a mount distance 2.2 cm
// above the distance where the true AABBs of the bodies start to meet
// (finer grids gain < 1 cm; exact_check_test measures it).
constexpr int kEnvelopeCells = 4;
constexpr int kEnvelopeSubdivisions = 2;

// An AABB in W that contains every body of `robot` for every reachable TCP
// of its workspace: the union over a grid of sub-boxes of the swept world
// AABBs (SweptBounds, each proven to contain the bodies over its sub-box,
// swept_bodies.cc), grown by kCellPad to cover the rounding of the union.
Aabb ReachEnvelope(const DeltaRobot& robot) {
  const std::array<uint32_t, 3> grid = {kEnvelopeCells, kEnvelopeCells, kEnvelopeCells};
  Aabb env;
  SweptOptions options;
  options.subdivisions = kEnvelopeSubdivisions;
  std::array<Aabb, kMaxBodies> bounds;
  int count = 0;
  for (uint32_t i = 0; i < grid[0]; ++i) {
    for (uint32_t j = 0; j < grid[1]; ++j) {
      for (uint32_t k = 0; k < grid[2]; ++k) {
        // GridCellBox's cells cover the closed workspace box (their edges
        // are the same doubles and the outer edges are min and max, padded).
        const TcpBox box = GridCellBox(robot.config(), grid, {i, j, k});
        SweptBounds(robot, box, options, &bounds, &count);
        for (int b = 0; b < count; ++b) env.Extend(bounds[b]);
      }
    }
  }
  env.lo.array() -= kCellPad;
  env.hi.array() += kCellPad;
  return env;
}


}  // namespace

std::vector<RobotPair> PlanPairs(const CellConfig& config, const std::vector<DeltaRobot>& robots) {
  std::vector<RobotPair> pairs;
  const int n = static_cast<int>(robots.size());
  if (!config.pairs_auto) {
    for (const auto& [a, b] : config.pairs) {
      if (a < 0 || b < 0 || a >= n || b >= n || a == b) continue;  // validated by the loader
      pairs.push_back(RobotPair{std::min(a, b), std::max(a, b)});
    }
    std::sort(pairs.begin(), pairs.end(), [](const RobotPair& x, const RobotPair& y) {
      return x.a != y.a ? x.a < y.a : x.b < y.b;
    });
    pairs.erase(std::unique(pairs.begin(), pairs.end(),
                            [](const RobotPair& x, const RobotPair& y) {
                              return x.a == y.a && x.b == y.b;
                            }),
                pairs.end());
    return pairs;
  }
  std::vector<Aabb> envelopes;
  envelopes.reserve(n);
  for (const DeltaRobot& robot : robots) envelopes.push_back(ReachEnvelope(robot));
  // Dropping a pair is safe only because the envelopes are proven (they
  // contain every body at every reachable TCP): disjoint envelopes mean the
  // two robots can never touch.
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (envelopes[a].Overlaps(envelopes[b])) pairs.push_back(RobotPair{a, b});
    }
  }
  return pairs;
}

ExactChecker MakeExactChecker(const CellConfig& config) {
  std::vector<DeltaRobot> robots;
  robots.reserve(config.robots.size());
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  return ExactChecker(config, PlanPairs(config, robots));
}

}  // namespace ctab
