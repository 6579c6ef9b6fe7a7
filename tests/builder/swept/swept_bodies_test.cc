// Property tests of the cell-swept bodies (builder/swept/swept_bodies.cc):
// every corner of every exact body at a point of a cell lies in the swept
// body of the cell; swept bodies overlap whenever exact bodies at points of
// the cells do; and a negative control showing the containment test bites.
// Also measures the mean volume ratio swept / exact (cell centre).
#include "builder/swept/swept_bodies.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>

#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "common/model/sat.h"
#include "common/grid.h"
#include "tests/common/model/model_test_util.h"

namespace ctab {
namespace {

using testing::LoadShipped;
using testing::ShippedConfigNames;

struct Cell {
  int config = 0, robot = 0;
  std::array<uint32_t, 3> index{};
};

class SweptBodiesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const std::string& name : ShippedConfigNames()) {
      configs_.push_back(LoadShipped(name));
      ASSERT_GE(configs_.back().robots.size(), 2u) << name;
      std::vector<DeltaRobot> robots;
      for (const RobotConfig& r : configs_.back().robots) robots.emplace_back(r);
      robots_.push_back(std::move(robots));
    }
  }

  Cell RandomCell(std::mt19937_64& rng, int config = -1) const {
    Cell c;
    c.config = config >= 0 ? config : static_cast<int>(rng() % configs_.size());
    c.robot = static_cast<int>(rng() % configs_[c.config].robots.size());
    for (int k = 0; k < 3; ++k)
      c.index[k] = static_cast<uint32_t>(rng() % configs_[c.config].grid[k]);
    return c;
  }

  const DeltaRobot& RobotOf(const Cell& c) const { return robots_[c.config][c.robot]; }

  TcpBox BoxOf(const Cell& c) const {
    return GridCellBox(configs_[c.config].robots[c.robot], configs_[c.config].grid, c.index);
  }

  // A point of the (unpadded) cell; with probability 1/4 per coordinate it is
  // snapped to the cell's lower or upper edge, where extremes tend to be.
  Eigen::Vector3d RandomPointIn(const Cell& c, std::mt19937_64& rng) const {
    const RobotConfig& r = configs_[c.config].robots[c.robot];
    Eigen::Vector3d p;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; k < 3; ++k) {
      const AxisGrid axis(r.workspace.min[k], r.workspace.max[k], configs_[c.config].grid[k]);
      const double lo = axis.lower(c.index[k]), hi = axis.upper(c.index[k]);
      const uint64_t pick = rng() % 8;
      if (pick == 0) {
        p[k] = lo;
      } else if (pick == 1) {
        p[k] = hi;
      } else {
        p[k] = lo + (hi - lo) * unit(rng);
      }
    }
    return p;
  }

  struct Containment {
    int64_t draws = 0, reachable = 0, corners = 0, violations = 0;
    double worst_excess = -1e300;      // max over corners of (|local| - half), metres
    double worst_arm_excess = -1e300;  // the same, lower arms only
  };

  // Draws `cells` random cells (all configs, robots, grids) and
  // `points_per_cell` points in each; counts corners of exact bodies at the
  // point that fall outside the cell's swept bodies, each grown by `grow`
  // (negative for the negative control).
  Containment CheckContainment(int cells, int points_per_cell, const SweptOptions& options,
                               double grow, uint64_t seed) const {
    Containment out;
    std::mt19937_64 rng(seed);
    BodySet swept, exact;
    for (int c = 0; c < cells; ++c) {
      const Cell cell = RandomCell(rng);
      const DeltaRobot& robot = RobotOf(cell);
      SweptBodies(robot, BoxOf(cell), options, &swept);
      for (int b = 0; b < swept.count; ++b) swept.body[b].half.array() += grow;
      for (int s = 0; s < points_per_cell; ++s) {
        ++out.draws;
        if (!robot.Bodies(RandomPointIn(cell, rng), &exact)) continue;
        ++out.reachable;
        EXPECT_EQ(exact.count, swept.count);
        for (int b = 0; b < exact.count; ++b) {
          const Obb& box = swept.body[b];
          for (const Eigen::Vector3d& corner : exact.body[b].Corners()) {
            ++out.corners;
            const Eigen::Vector3d local = box.axes.transpose() * (corner - box.center);
            const double excess = (local.cwiseAbs() - box.half).maxCoeff();
            out.worst_excess = std::max(out.worst_excess, excess);
            if (b < 3) out.worst_arm_excess = std::max(out.worst_arm_excess, excess);
            // Tolerance 0: rounding is already inside the box (kCellPad), so
            // any tolerance here could only hide a real violation.
            if (!box.Contains(corner, 0.0)) ++out.violations;
          }
        }
      }
    }
    return out;
  }

  std::vector<CellConfig> configs_;
  std::vector<std::vector<DeltaRobot>> robots_;
};

TEST_F(SweptBodiesTest, EveryExactCornerLiesInTheSweptBodyMillionDraws) {
  // 2000 cells x 500 points = 1e6 (cell, point) draws at the default k.
  const Containment r = CheckContainment(2000, 500, SweptOptions{}, 0.0, 1);
  std::printf(
      "draws %lld reachable %lld corners %lld violations %lld worst excess %.3e m (arms %.3e m)\n",
      static_cast<long long>(r.draws), static_cast<long long>(r.reachable),
      static_cast<long long>(r.corners), static_cast<long long>(r.violations), r.worst_excess,
      r.worst_arm_excess);
  EXPECT_GE(r.draws, 1000000);
  EXPECT_GT(r.reachable, r.draws * 99 / 100);  // the shipped workspaces are reachable
  EXPECT_EQ(r.violations, 0);
  EXPECT_LT(r.worst_excess, -kCellPad / 2);  // inside by at least part of the pad
}

TEST_F(SweptBodiesTest, AdversarialSearchFindsNoCornerOutside) {
  // Random draws may miss the worst TCP of a cell; here, for every arm,
  // swept axis, sign and corner, a coordinate hill climb over the cell
  // looks for the TCP that pushes that corner farthest out.
  std::mt19937_64 rng(55);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = -1e300;
  int64_t climbs = 0;
  for (int c = 0; c < 100; ++c) {
    const Cell cell = RandomCell(rng);
    const DeltaRobot& robot = RobotOf(cell);
    const TcpBox box = BoxOf(cell);
    BodySet swept;
    SweptBodies(robot, box, SweptOptions{}, &swept);
    for (int b = 0; b < 3; ++b) {
      for (int axis = 0; axis < 3; ++axis) {
        for (double sign : {-1.0, 1.0}) {
          for (int corner = 0; corner < 8; ++corner) {
            auto excess = [&](const Eigen::Vector3d& p) {
              BodySet exact;
              if (!robot.Bodies(p, &exact)) return -1e300;
              const Eigen::Vector3d local =
                  swept.body[b].axes.transpose() *
                  (exact.body[b].Corners()[corner] - swept.body[b].center);
              return sign * local[axis] - swept.body[b].half[axis];
            };
            Eigen::Vector3d p;
            for (int d = 0; d < 3; ++d) p[d] = box.lo[d] + (box.hi[d] - box.lo[d]) * u(rng);
            double best = excess(p);
            for (double step = 0.5; step > 1e-6;) {
              bool improved = false;
              for (int d = 0; d < 3; ++d) {
                for (double s : {-1.0, 1.0}) {
                  Eigen::Vector3d q = p;
                  q[d] =
                      std::clamp(q[d] + s * step * (box.hi[d] - box.lo[d]), box.lo[d], box.hi[d]);
                  const double e = excess(q);
                  if (e > best) {
                    best = e;
                    p = q;
                    improved = true;
                  }
                }
              }
              if (!improved) step *= 0.5;
            }
            ++climbs;
            worst = std::max(worst, best);
            EXPECT_LT(best, 0.0) << "cell " << cell.index[0] << " " << cell.index[1] << " "
                                 << cell.index[2] << " body " << b << " axis " << axis;
          }
        }
      }
    }
  }
  std::printf("%lld climbs, worst corner excess %.3e m (negative: inside)\n",
              static_cast<long long>(climbs), worst);
}

TEST_F(SweptBodiesTest, ContainmentHoldsForOtherSubdivisions) {
  // k = 1 (one interval over the whole cell) and an odd k.
  for (int k : {1, 3}) {
    SweptOptions options;
    options.subdivisions = k;
    const Containment r = CheckContainment(400, 250, options, 0.0, 100 + k);
    EXPECT_EQ(r.violations, 0) << "k=" << k;
    EXPECT_GT(r.corners, 0);
  }
}

TEST_F(SweptBodiesTest, SweptBoundsHoldEveryExactCorner) {
  // The world AABBs used for reach envelopes: 400 cells x 250 points.
  std::mt19937_64 rng(77);
  int64_t corners = 0, violations = 0;
  std::array<Aabb, kMaxBodies> bounds;
  BodySet exact, swept;
  for (int c = 0; c < 400; ++c) {
    const Cell cell = RandomCell(rng);
    int count = 0;
    SweptBounds(RobotOf(cell), BoxOf(cell), SweptOptions{}, &bounds, &count);
    SweptBodies(RobotOf(cell), BoxOf(cell), SweptOptions{}, &swept);
    ASSERT_EQ(count, swept.count);
    for (int b = 0; b < count; ++b) {
      // Never looser than the AABB of the swept box.
      const Aabb loose = BoundsOf(swept.body[b]);
      EXPECT_TRUE((bounds[b].lo.array() >= loose.lo.array() - 1e-9).all());
      EXPECT_TRUE((bounds[b].hi.array() <= loose.hi.array() + 1e-9).all());
    }
    for (int s = 0; s < 250; ++s) {
      if (!RobotOf(cell).Bodies(RandomPointIn(cell, rng), &exact)) continue;
      for (int b = 0; b < exact.count; ++b) {
        for (const Eigen::Vector3d& corner : exact.body[b].Corners()) {
          ++corners;
          if ((corner.array() < bounds[b].lo.array()).any() ||
              (corner.array() > bounds[b].hi.array()).any()) {
            ++violations;
          }
        }
      }
    }
  }
  EXPECT_GT(corners, 100000);
  EXPECT_EQ(violations, 0);
}

TEST(SweptBodiesBoundaryTest, ContainmentHoldsNearTheReachabilityBoundary) {
  // A workspace (not one the loader would accept) that runs into the
  // stretched-arm limit z = -sqrt(1.15^2 - 0.14^2) = -1.14145 on the axis:
  // some cells are partly unreachable and |K/rho| gets close to 1, where
  // acos is ill-conditioned (step (7) of swept_bodies.cc).
  RobotConfig r;
  r.name = "edge";
  r.kind = "delta3";
  r.geometry = {0.200, 0.350, 0.800, 0.060, 0.100, 0.012};
  r.workspace = {{-0.08, -0.08, -1.1416}, {0.08, 0.08, -1.10}};
  const std::array<uint32_t, 3> grid = {8, 8, 16};
  const DeltaRobot robot(r);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int64_t reachable = 0, violations = 0;
  BodySet swept, exact;
  for (int k : {1, 4}) {
    SweptOptions options;
    options.subdivisions = k;
    for (uint32_t cz = 0; cz < grid[2]; ++cz) {
      for (int c = 0; c < 20; ++c) {
        const std::array<uint32_t, 3> cell = {static_cast<uint32_t>(rng() % 8),
                                              static_cast<uint32_t>(rng() % 8), cz};
        const TcpBox box = GridCellBox(r, grid, cell);
        SweptBodies(robot, box, options, &swept);
        for (int b = 0; b < swept.count; ++b) {
          // Finite even where the cell crosses the boundary (no NaN may
          // reach an AABB prefilter).
          ASSERT_TRUE(swept.body[b].center.allFinite() && swept.body[b].half.allFinite());
        }
        for (int s = 0; s < 300; ++s) {
          Eigen::Vector3d p;
          for (int d = 0; d < 3; ++d)
            p[d] = box.lo[d] + kCellPad + (box.hi[d] - box.lo[d] - 2 * kCellPad) * u(rng);
          if (!robot.Bodies(p, &exact)) continue;
          ++reachable;
          for (int b = 0; b < exact.count; ++b) {
            for (const Eigen::Vector3d& corner : exact.body[b].Corners()) {
              if (!swept.body[b].Contains(corner, 0.0)) ++violations;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(reachable, 10000);
  EXPECT_EQ(violations, 0);
}

TEST(SweptBodiesBoundaryTest, UnreachableCellGivesFiniteBoxes) {
  RobotConfig r;
  r.name = "far";
  r.kind = "delta3";
  r.geometry = {0.200, 0.350, 0.800, 0.060, 0.100, 0.012};
  r.workspace = {{3.0, 3.0, -0.8}, {3.5, 3.5, -0.5}};  // beyond any reach
  const DeltaRobot robot(r);
  BodySet swept;
  SweptBodies(robot, GridCellBox(r, {2, 2, 2}, {0, 1, 0}), SweptOptions{}, &swept);
  ASSERT_EQ(swept.count, 3);
  for (int b = 0; b < 3; ++b) {
    EXPECT_TRUE(swept.body[b].center.allFinite());
    EXPECT_TRUE(swept.body[b].half.allFinite());
  }
}

// The AVX-512 support bounds (swept_bodies.cc, eight sub-boxes per lane
// group) against the scalar ones, bit for bit: every body of every cell of
// every shipped config's robots at their own grids, and near the
// reachability boundary, for subdivisions whose sub-box counts fill whole
// groups (2, 4) and leave partial ones (1, 3, 5), in SweptBodies, SweptBodies_B
// and SweptBounds. Without AVX-512 both runs take the scalar path and the
// test says so.
bool SameBits(const Obb& x, const Obb& y) {
  return std::memcmp(x.center.data(), y.center.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(x.axes.data(), y.axes.data(), sizeof(double) * 9) == 0 &&
         std::memcmp(x.half.data(), y.half.data(), sizeof(double) * 3) == 0;
}

TEST_F(SweptBodiesTest, SimdAndScalarSupportBoundsGiveTheSameBits) {
  if (!__builtin_cpu_supports("avx512f")) {
    std::printf("no AVX-512F: the SIMD support bounds are not tested on this CPU\n");
  }
  RobotConfig edge;  // the boundary test's workspace, partly unreachable
  edge.name = "edge";
  edge.kind = "delta3";
  edge.geometry = {0.200, 0.350, 0.800, 0.060, 0.100, 0.012};
  edge.workspace = {{-0.08, -0.08, -1.1416}, {0.08, 0.08, -1.10}};
  struct Job {
    const RobotConfig* config;
    std::array<uint32_t, 3> grid;
    int subdivisions;
    int stride;  // every stride-th cell
  };
  std::vector<Job> jobs;
  for (const CellConfig& c : configs_) {
    for (const RobotConfig& r : c.robots) {
      jobs.push_back({&r, c.grid, 4, c.grid[0] > 16 ? 31 : 3});
      for (int k : {1, 2, 3, 5}) jobs.push_back({&r, c.grid, k, 97});
    }
  }
  for (int k : {1, 3, 4}) jobs.push_back({&edge, {8, 8, 16}, k, 1});
  int64_t bodies = 0, differ = 0;
  for (const Job& job : jobs) {
    const DeltaRobot robot(*job.config);
    SweptOptions options;
    options.subdivisions = job.subdivisions;
    const uint64_t n = uint64_t{job.grid[0]} * job.grid[1] * job.grid[2];
    for (uint64_t c = 0; c < n; c += job.stride) {
      const std::array<uint32_t, 3> cell = {
          static_cast<uint32_t>(c / (uint64_t{job.grid[1]} * job.grid[2])),
          static_cast<uint32_t>((c / job.grid[2]) % job.grid[1]),
          static_cast<uint32_t>(c % job.grid[2])};
      const TcpBox box = GridCellBox(*job.config, job.grid, cell);
      BodySet simd, scalar, simd_b, scalar_b;
      std::array<Aabb, kMaxBodies> simd_bounds, scalar_bounds;
      int simd_count = 0, scalar_count = 0;
      SetSweptKernelForTesting(SweptKernel::kAuto);
      SweptBodies(robot, box, options, &simd);
      SweptBodies_B(robot, box, options, &simd_b);
      SweptBounds(robot, box, options, &simd_bounds, &simd_count);
      SetSweptKernelForTesting(SweptKernel::kScalar);
      SweptBodies(robot, box, options, &scalar);
      SweptBodies_B(robot, box, options, &scalar_b);
      SweptBounds(robot, box, options, &scalar_bounds, &scalar_count);
      SetSweptKernelForTesting(SweptKernel::kAuto);
      ASSERT_EQ(simd.count, scalar.count);
      ASSERT_EQ(simd_count, scalar_count);
      for (int b = 0; b < simd.count; ++b) {
        ++bodies;
        const bool same =
            SameBits(simd.body[b], scalar.body[b]) && SameBits(simd_b.body[b], scalar_b.body[b]) &&
            std::memcmp(simd_bounds[b].lo.data(), scalar_bounds[b].lo.data(), 24) == 0 &&
            std::memcmp(simd_bounds[b].hi.data(), scalar_bounds[b].hi.data(), 24) == 0;
        if (!same) ++differ;
      }
    }
  }
  EXPECT_GT(bodies, 20000);
  EXPECT_EQ(differ, 0);
}

TEST_F(SweptBodiesTest, NegativeControlShrunkBoxesAreCaught) {
  // Shrinking every swept box by 1 mm must produce violations: the
  // containment test above is able to fail, and the boxes are tight to
  // better than a millimetre somewhere.
  const Containment r = CheckContainment(200, 200, SweptOptions{}, -1e-3, 7);
  std::printf("shrunk by 1 mm: %lld of %lld corners outside\n",
              static_cast<long long>(r.violations), static_cast<long long>(r.corners));
  EXPECT_GT(r.violations, 0);
}

TEST_F(SweptBodiesTest, SweptBodiesOverlapWheneverExactBodiesOverlap) {
  // Random configurations of every checked pair of every shipped config;
  // whenever the exact bodies collide, the swept bodies of the two cells
  // must overlap. Rejection sampling finds colliding draws; each colliding
  // draw's cell pair is then probed at more point pairs.
  std::mt19937_64 rng(3);
  int colliding = 0, probed = 0;
  for (size_t ci = 0; ci < configs_.size(); ++ci) {
    const CellConfig& config = configs_[ci];
    ExactChecker checker = MakeExactChecker(config);
    for (size_t k = 0; k < checker.pairs().size(); ++k) {
      const RobotPair pair = checker.pairs()[k];
      int found = 0;
      for (int attempt = 0; attempt < 200000 && found < 300; ++attempt) {
        Cell ca, cb;
        ca.config = cb.config = static_cast<int>(ci);
        ca.robot = pair.a;
        cb.robot = pair.b;
        for (int d = 0; d < 3; ++d) {
          ca.index[d] = static_cast<uint32_t>(rng() % config.grid[d]);
          cb.index[d] = static_cast<uint32_t>(rng() % config.grid[d]);
        }
        std::vector<double> tcp(3 * config.robots.size(), 0.0);
        const Eigen::Vector3d pa = RandomPointIn(ca, rng), pb = RandomPointIn(cb, rng);
        for (int d = 0; d < 3; ++d) {
          tcp[3 * pair.a + d] = pa[d];
          tcp[3 * pair.b + d] = pb[d];
        }
        if (!checker.PairCollides(static_cast<int>(k), tcp.data())) continue;
        ++found;
        ++colliding;
        BodySet sa, sb;
        SweptBodies(RobotOf(ca), BoxOf(ca), SweptOptions{}, &sa);
        SweptBodies(RobotOf(cb), BoxOf(cb), SweptOptions{}, &sb);
        bool overlap = false;
        for (int i = 0; i < sa.count && !overlap; ++i) {
          for (int j = 0; j < sb.count && !overlap; ++j)
            overlap = ObbOverlap(sa.body[i], sb.body[j]);
        }
        EXPECT_TRUE(overlap) << config.cell << " pair " << k;
        // More point pairs of the same cells: any exact collision among
        // them is covered by the same swept overlap.
        for (int s = 0; s < 20; ++s) {
          const Eigen::Vector3d qa = RandomPointIn(ca, rng), qb = RandomPointIn(cb, rng);
          for (int d = 0; d < 3; ++d) {
            tcp[3 * pair.a + d] = qa[d];
            tcp[3 * pair.b + d] = qb[d];
          }
          ++probed;
          if (checker.PairCollides(static_cast<int>(k), tcp.data())) {
            EXPECT_TRUE(overlap);
          }
        }
      }
      EXPECT_GT(found, 50) << config.cell << " pair " << k << ": too few colliding draws";
    }
  }
  std::printf("colliding draws %d, extra point pairs probed %d\n", colliding, probed);
}

TEST_F(SweptBodiesTest, ToolBoxIsTheToolGrownByTheHalfCell) {
  const CellConfig& config = configs_[2];  // three_delta_line carries tools
  ASSERT_FALSE(config.robots[0].tools.empty());
  const DeltaRobot robot(config.robots[0]);
  const TcpBox box = GridCellBox(config.robots[0], config.grid, {3, 5, 7});
  BodySet swept;
  SweptBodies(robot, box, SweptOptions{}, &swept);
  const ToolBox& tool = config.robots[0].tools[0];
  const Obb& s = swept.body[3];
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.half[k], tool.half_extents[k] + 0.5 * (box.hi[k] - box.lo[k]), 2 * kCellPad);
    EXPECT_NEAR(s.center[k] - robot.X_WB().translation()[k],
                0.5 * (box.lo[k] + box.hi[k]) + tool.center[k], 1e-12);
  }
}

TEST_F(SweptBodiesTest, GridCellBoxHoldsEveryPointMappedToTheCell) {
  // Points at and next to the cell edges (one ulp either side) that
  // AxisGrid::CellOf maps to the cell lie in GridCellBox.
  const RobotConfig& r = configs_[0].robots[1];
  for (int k = 0; k < 3; ++k) {
    const AxisGrid axis(r.workspace.min[k], r.workspace.max[k], configs_[0].grid[k]);
    for (uint32_t j = 0; j < axis.cells; ++j) {
      std::array<uint32_t, 3> cell = {0, 0, 0};
      cell[k] = j;
      const TcpBox box = GridCellBox(r, configs_[0].grid, cell);
      for (double edge : {axis.lower(j), axis.upper(j)}) {
        for (double p : {std::nextafter(edge, -1e9), edge, std::nextafter(edge, 1e9)}) {
          if (!axis.Contains(p) || axis.CellOf(p) != j) continue;
          EXPECT_GE(p, box.lo[k]);
          EXPECT_LE(p, box.hi[k]);
        }
      }
    }
  }
}

TEST_F(SweptBodiesTest, VolumeRatioSweptOverExact) {
  // Mean over random cells and lower arms of vol(swept) / vol(exact at the
  // cell centre), for the two benchmark grids and k = 1, 2, 4, 8.
  const int kCells = 200;
  // sampled_ratio: the same for the smallest box with the swept box's axes
  // that holds the exact bodies at 9^3 points of the cell (a lower bound on
  // what any valid box with those axes can reach), to show the slack.
  std::printf("%-16s %3s %10s %10s %10s %12s\n", "config", "k", "arm_ratio", "sampled", "all_ratio",
              "us_per_cell");
  for (int config = 0; config < 2; ++config) {
    double previous = 1e300;
    for (int k : {1, 2, 4, 8}) {
      std::mt19937_64 rng(42);  // same cells for every k
      SweptOptions options;
      options.subdivisions = k;
      double arm_sum = 0, all_sum = 0, sampled_sum = 0;
      int arm_n = 0, all_n = 0;
      double seconds = 0;
      BodySet swept, exact;
      for (int c = 0; c < kCells; ++c) {
        const Cell cell = RandomCell(rng, config);
        const TcpBox box = BoxOf(cell);
        const auto start = std::chrono::steady_clock::now();
        SweptBodies(RobotOf(cell), box, options, &swept);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        ASSERT_TRUE(RobotOf(cell).Bodies(0.5 * (box.lo + box.hi), &exact));
        Eigen::Vector3d lo[3], hi[3];
        for (int b = 0; b < 3; ++b) {
          lo[b].setConstant(1e300);
          hi[b].setConstant(-1e300);
        }
        constexpr int kS = 9;
        for (int s = 0; s < kS * kS * kS; ++s) {
          const Eigen::Vector3d f(s % kS, (s / kS) % kS, s / (kS * kS));
          BodySet at;
          if (!RobotOf(cell).Bodies(box.lo + (box.hi - box.lo).cwiseProduct(f / (kS - 1)), &at))
            continue;
          for (int b = 0; b < 3; ++b) {
            for (const Eigen::Vector3d& corner : at.body[b].Corners()) {
              const Eigen::Vector3d local = swept.body[b].axes.transpose() * corner;
              lo[b] = lo[b].cwiseMin(local);
              hi[b] = hi[b].cwiseMax(local);
            }
          }
        }
        for (int b = 0; b < 3; ++b) {
          sampled_sum += (hi[b] - lo[b]).prod() / exact.body[b].Volume();
        }
        for (int b = 0; b < exact.count; ++b) {
          const double ratio = swept.body[b].Volume() / exact.body[b].Volume();
          // The swept box of an arm has the centre box's axes and contains
          // it, so it is at least as large along each of them.
          EXPECT_GE(ratio, 1.0 - 1e-9);
          all_sum += ratio;
          ++all_n;
          if (b < 3) {
            arm_sum += ratio;
            ++arm_n;
          }
        }
      }
      const double arm_mean = arm_sum / arm_n;
      std::printf("%-16s %3d %10.4f %10.4f %10.4f %12.1f\n", configs_[config].cell.c_str(), k,
                  arm_mean, sampled_sum / arm_n, all_sum / all_n, 1e6 * seconds / kCells);
      // Subdividing never loosens the bound much (it is a max over a finer
      // cover); allow the interval noise of one level.
      EXPECT_LE(arm_mean, previous * 1.001);
      previous = arm_mean;
    }
  }
}

}  // namespace
}  // namespace ctab
