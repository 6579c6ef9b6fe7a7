// The per-robot-cell body bounds (builder/sample/cell_bounds.h) and the
// pruned exact check built on them (common/model/cell_bounds.h):
// - every body the model computes at a TCP lies in its cell's stored box,
//   one grid step inside it (random TCPs, cell edges included);
// - the pruned check (MeetingPairs, bodies on demand in one BodyCache for
//   all pairs of a query) gives the full check's state for every pair, on
//   uniform queries and on queries bisected to the collision surface;
// - negative controls: boxes shrunk towards their centres miss bodies and
//   change answers, and without the reachability rule an unreachable TCP
//   would be missed (the rule's cells store the whole grid).
#include "builder/sample/cell_bounds.h"

#include <gtest/gtest.h>

#include <bit>
#include <random>
#include <string>
#include <vector>

#include "builder/swept/pair_plan.h"
#include "builder/swept/swept_bodies.h"
#include "common/grid.h"
#include "common/model/cell_bounds.h"
#include "common/model/exact_check.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {

struct Case {
  const char* name;
  const char* config;
  uint32_t grid;
  bool booms;  // a boom tool on every robot (tool bodies too)
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

CellConfig ConfigOf(const Case& c) {
  CellConfig config = testing::LoadConfig(c.config, {c.grid, c.grid, c.grid});
  if (c.booms) {
    for (RobotConfig& r : config.robots) r.tools.push_back({{0.0, 0.0, -0.05}, {0.2, 0.12, 0.05}});
  }
  return config;
}

// Robot r's grid cell of its TCP (AxisGrid::CellOf, as the runtime maps it).
std::array<uint32_t, 3> CellOf(const CellConfig& config, int r, const double* tcp) {
  std::array<uint32_t, 3> c;
  const WorkspaceBox& ws = config.robots[r].workspace;
  for (int k = 0; k < 3; ++k) c[k] = AxisGrid(ws.min[k], ws.max[k], config.grid[k]).CellOf(tcp[k]);
  return c;
}

const uint8_t* Boxes(const CellBoundsContent& b, const CellConfig& config, int r, int bodies,
                     const std::array<uint32_t, 3>& c) {
  const uint64_t index = (uint64_t{c[0]} * config.grid[1] + c[1]) * config.grid[2] + c[2];
  return b.robots[r].data() + index * bodies * kCellBoundBytes;
}

// Shrinks every stored interval towards its centre to `keep` of its width
// (the negative control: no longer a bound).
CellBoundsContent Shrunk(CellBoundsContent b, double keep) {
  for (std::vector<uint8_t>& bytes : b.robots) {
    for (size_t at = 0; at + kCellBoundBytes <= bytes.size(); at += kCellBoundBytes) {
      for (int a = 0; a < 3; ++a) {
        const double lo = bytes[at + a], hi = bytes[at + 3 + a], mid = 0.5 * (lo + hi);
        bytes[at + a] = static_cast<uint8_t>(mid - 0.5 * keep * (hi - lo));
        bytes[at + 3 + a] = static_cast<uint8_t>(mid + 0.5 * keep * (hi - lo) + 0.5);
      }
    }
  }
  return b;
}

std::vector<double> Uniform(const CellConfig& config, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> q(3 * config.robots.size());
  for (size_t r = 0; r < config.robots.size(); ++r) {
    for (int a = 0; a < 3; ++a) {
      const WorkspaceBox& ws = config.robots[r].workspace;
      q[3 * r + a] = ws.min[a] + (ws.max[a] - ws.min[a]) * unit(rng);
    }
  }
  return q;
}

// Uniform queries, then as many bisected between a free and a colliding
// one (within ~1e-12 of the surface, where the answers are decided by
// single body pairs).
std::vector<std::vector<double>> Queries(const CellConfig& config, const ExactChecker& checker,
                                         size_t n, std::mt19937_64& rng) {
  std::vector<std::vector<double>> out, free_points, hit_points;
  while (out.size() < n / 2 || (hit_points.empty() && out.size() < 200000)) {
    std::vector<double> q = Uniform(config, rng);
    (checker.Check(q.data()).pair_mask != 0 ? hit_points : free_points).push_back(q);
    if (out.size() < n / 2) out.push_back(q);
  }
  EXPECT_FALSE(hit_points.empty());
  EXPECT_FALSE(free_points.empty());
  if (hit_points.empty() || free_points.empty()) return out;
  for (size_t i = 0; out.size() < n; ++i) {
    std::vector<double> f = free_points[i % free_points.size()];
    std::vector<double> c = hit_points[(i * 7) % hit_points.size()];
    std::vector<double> mid(f.size());
    for (int it = 0; it < 40; ++it) {
      for (size_t j = 0; j < f.size(); ++j) mid[j] = 0.5 * (f[j] + c[j]);
      (checker.Check(mid.data()).pair_mask != 0 ? c : f) = mid;
    }
    out.push_back(i % 2 == 0 ? c : f);
  }
  return out;
}

struct Compared {
  int queries = 0, pairs = 0, differ = 0, colliding = 0, pruned = 0, skipped_arms = 0;
  long arms = 0, tests = 0;  // arms computed and body pairs tested, summed over pair states
};

// Every pair of every query: full PairState against the pruned one with
// one cache per query.
Compared Compare(const CellConfig& config, const ExactChecker& checker,
                 const CellBoundsContent& bounds, const std::vector<std::vector<double>>& queries) {
  Compared out;
  BodyCache cache;
  for (const std::vector<double>& q : queries) {
    ++out.queries;
    cache.Reset();
    for (size_t k = 0; k < checker.pairs().size(); ++k) {
      const RobotPair& p = checker.pairs()[k];
      const int na = checker.body_count(p.a), nb = checker.body_count(p.b);
      const BodyPairMask mask =
          MeetingPairs(Boxes(bounds, config, p.a, na, CellOf(config, p.a, &q[3 * p.a])), na,
                       Boxes(bounds, config, p.b, nb, CellOf(config, p.b, &q[3 * p.b])), nb);
      const int full = checker.PairState(static_cast<int>(k), q.data());
      const int pruned = checker.PairState(static_cast<int>(k), q.data(), mask, &cache);
      ++out.pairs;
      out.differ += full != pruned;
      out.colliding += full == 1;
      const BodyPairMask all = AllBodyPairs(na, nb);
      out.pruned += mask.rows != all.rows;
      out.skipped_arms += (mask.need_a & 7) != 7 || (mask.need_b & 7) != 7;
      out.arms += std::popcount(mask.need_a & 7u) + std::popcount(mask.need_b & 7u);
      for (int i = 0; i < na; ++i) out.tests += std::popcount(unsigned{mask.rows[i]});
    }
  }
  return out;
}

class CellBoundsTest : public ::testing::TestWithParam<Case> {};

TEST_P(CellBoundsTest, EveryComputedBodyLiesInItsCellBox) {
  const CellConfig config = ConfigOf(GetParam());
  const CellBoundsContent bounds = ComputeCellBounds(config, 2);
  ASSERT_EQ(bounds.robots.size(), config.robots.size());
  const CellBoundsContent shrunk = Shrunk(bounds, 0.5);
  BoundAxis axis[3];
  for (int a = 0; a < 3; ++a) axis[a] = {bounds.origin[a], bounds.step[a]};
  std::mt19937_64 rng(11);
  int checked = 0, outside_shrunk = 0, full_grid = 0;
  for (int draw = 0; draw < 20000; ++draw) {
    const int r = static_cast<int>(rng() % config.robots.size());
    const DeltaRobot robot(config.robots[r]);
    const Eigen::Vector3d p =
        testing::RandomTcpInCell(config.robots[r], config.grid, testing::RandomGridCell(config, rng),
                                 rng);
    BodySet bodies;
    ASSERT_TRUE(robot.Bodies(p, &bodies));
    const std::array<uint32_t, 3> cell = CellOf(config, r, p.data());
    const uint8_t* box = Boxes(bounds, config, r, bodies.count, cell);
    const uint8_t* small = Boxes(shrunk, config, r, bodies.count, cell);
    for (int k = 0; k < bodies.count; ++k) {
      // The AABB as the exact check's pre-test computes it.
      const Obb& b = bodies.body[k];
      const Eigen::Vector3d reach = b.axes.cwiseAbs() * b.half;
      bool out_small = false;
      for (int a = 0; a < 3; ++a) {
        const uint8_t lo = box[6 * k + a], hi = box[6 * k + 3 + a];
        full_grid += lo == 0 && hi == kCellBoundMax;
        // One step of guard on either side (QuantizeLo / QuantizeHi).
        EXPECT_LE(Dequantize(lo, axis[a]) + axis[a].step, b.center[a] - reach[a])
            << "robot " << r << " body " << k << " axis " << a;
        EXPECT_GE(Dequantize(hi, axis[a]) - axis[a].step, b.center[a] + reach[a])
            << "robot " << r << " body " << k << " axis " << a;
        out_small |= Dequantize(small[6 * k + a], axis[a]) > b.center[a] - reach[a] ||
                     Dequantize(small[6 * k + 3 + a], axis[a]) < b.center[a] + reach[a];
      }
      outside_shrunk += out_small;
      ++checked;
    }
  }
  std::printf("%s: %d bodies inside their cell boxes; shrunk boxes missed %d; %d whole-grid axes\n",
              GetParam().name, checked, outside_shrunk, full_grid);
  EXPECT_GT(outside_shrunk, 0) << "the negative control must miss bodies";
}

TEST_P(CellBoundsTest, PrunedCheckAnswersAsTheFullCheck) {
  const CellConfig config = ConfigOf(GetParam());
  const ExactChecker checker = MakeExactChecker(config);
  const CellBoundsContent bounds = ComputeCellBounds(config, 2);
  std::mt19937_64 rng(12);
  const std::vector<std::vector<double>> queries = Queries(config, checker, 4000, rng);
  const Compared c = Compare(config, checker, bounds, queries);
  std::printf("%s: %d queries, %d pair states, %d colliding, %d pruned (%d leave an arm out; "
              "per pair state %.2f of 6 arms, %.2f body pairs tested), %d differ\n",
              GetParam().name, c.queries, c.pairs, c.colliding, c.pruned, c.skipped_arms,
              static_cast<double>(c.arms) / c.pairs, static_cast<double>(c.tests) / c.pairs,
              c.differ);
  EXPECT_EQ(c.differ, 0);
  EXPECT_GT(c.colliding, 0);
  EXPECT_GT(c.pruned, 0) << "the bounds must prune something to be tested";
  // Negative control: boxes shrunk to a quarter of their width are no
  // bounds, and queries on the collision surface must show it.
  const Compared bad = Compare(config, checker, Shrunk(bounds, 0.25), queries);
  std::printf("%s: shrunk boxes: %d of %d pair states differ\n", GetParam().name, bad.differ,
              bad.pairs);
  EXPECT_GT(bad.differ, 0);
}

INSTANTIATE_TEST_SUITE_P(Configs, CellBoundsTest,
                         ::testing::Values(Case{"two_delta_8", "two_delta", 8, false},
                                           Case{"two_delta_16", "two_delta", 16, false},
                                           Case{"two_delta_booms_8", "two_delta", 8, true},
                                           Case{"three_delta_line_8", "three_delta_line", 8, false},
                                           Case{"four_delta_conveyor_8", "four_delta_conveyor", 8,
                                                false}),
                         [](const auto& info) { return std::string(info.param.name); });

// A cell the reachability proof cannot settle stores the whole grid for
// every body, so the pruned check computes every arm there (and sees an
// unreachable TCP as the full check does). Over a robot's cells the
// proof must settle the shipped workspaces (or pruning would be lost),
// and a cell outside the reachable set must not be proven.
TEST(CellBoundsReach, ProofSettlesShippedCellsAndRefusesUnreachableOnes) {
  const CellConfig config = testing::LoadConfig("two_delta", {8, 8, 8});
  int proven = 0;
  for (uint32_t i = 0; i < 8; ++i) {
    for (uint32_t j = 0; j < 8; ++j) {
      for (uint32_t k = 0; k < 8; ++k) proven += CellProvenReachable(config.robots[0], config.grid, {i, j, k});
    }
  }
  EXPECT_EQ(proven, 512);
  // The same robot with its workspace lowered beyond the arms' reach.
  RobotConfig far = config.robots[0];
  far.workspace.min[2] -= 1.0;
  far.workspace.max[2] -= 1.0;
  const DeltaRobot robot(far);
  int unreachable_cells = 0, claimed = 0;
  for (uint32_t k = 0; k < 8; ++k) {
    const std::array<uint32_t, 3> cell = {4, 4, k};
    const TcpBox box = GridCellBox(far, config.grid, cell);
    BodySet b;
    const bool centre_reachable = robot.Bodies(0.5 * (box.lo + box.hi), &b);
    unreachable_cells += !centre_reachable;
    claimed += !centre_reachable && CellProvenReachable(far, config.grid, cell);
  }
  EXPECT_GT(unreachable_cells, 0);
  EXPECT_EQ(claimed, 0);
}

}  // namespace
}  // namespace ctab
