// Property tests of the core bodies (builder/swept/core_bodies.cc): every
// core, grown by kCorePad, lies in its body at every sampled TCP of its
// cell (random draws, coordinates often snapped to the cell's edges, where
// extremes live); a negative control shows the containment check bites
// (cores grown by 1 mm escape); cores exist where the argument says they
// should (tools at every shipped grid, lower arms at fine grids).
#include "builder/swept/core_bodies.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "builder/config/cell_config.h"
#include "common/model/delta_robot.h"
#include "common/grid.h"
#include "common/model/sat.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {

struct Tally {
  uint64_t cores = 0, arm_cores = 0, tool_cores = 0, checks = 0, violations = 0;
};


// Checks `cells` random cells of every robot of `config`, `points` TCPs
// each: every corner of every core grown by `grow` must lie in its body.
Tally Check(const CellConfig& config, int cells, int points, double grow, uint64_t seed) {
  Tally t;
  std::mt19937_64 rng(seed);
  for (const RobotConfig& rc : config.robots) {
    const DeltaRobot robot(rc);
    for (int c = 0; c < cells; ++c) {
      const std::array<uint32_t, 3> index = testing::RandomGridCell(config, rng);
      const TcpBox box = GridCellBox(rc, config.grid, index);
      BodySet cores;
      std::array<int, kMaxBodies> body_of{};
      CoreBodies(robot, box, &cores, &body_of);
      t.cores += cores.count;
      for (int j = 0; j < cores.count; ++j) (body_of[j] < 3 ? t.arm_cores : t.tool_cores)++;
      for (int s = 0; s < points && cores.count > 0; ++s) {
        const Eigen::Vector3d p = testing::RandomTcpInCell(rc, config.grid, index, rng);
        BodySet bodies;
        if (!robot.Bodies(p, &bodies)) continue;
        for (int j = 0; j < cores.count; ++j) {
          Obb grown = cores.body[j];
          grown.half.array() += grow;
          for (const Eigen::Vector3d& corner : grown.Corners()) {
            ++t.checks;
            if (!bodies.body[body_of[j]].Contains(corner)) ++t.violations;
          }
        }
      }
    }
  }
  return t;
}

TEST(CoreBodiesTest, ToolCoresHoldAtShippedGrid) {
  const CellConfig config = testing::LoadConfig("three_delta_line", {16, 16, 16});
  const Tally t = Check(config, 300, 200, kCorePad, 1);
  EXPECT_GT(t.tool_cores, 0u);
  EXPECT_GT(t.checks, 10000u);
  EXPECT_EQ(t.violations, 0u) << "of " << t.checks;
}

TEST(CoreBodiesTest, ArmCoresHoldAtFineGrids) {
  for (uint32_t n : {64u, 128u, 256u}) {
    const CellConfig config = testing::LoadConfig("two_delta", {n, n, n});
    const Tally t = Check(config, 300, 200, kCorePad, n);
    EXPECT_GT(t.arm_cores, 0u) << n;
    EXPECT_EQ(t.violations, 0u) << n << ": of " << t.checks;
  }
}

TEST(CoreBodiesTest, ArmCoresAtShippedGrids) {
  // The arms are 2.4 cm thick; over a 16-per-axis cell (5 x 5 x 1.6 cm)
  // they move by about their radius, over a 32-per-axis cell by less:
  // arm cores are rare at 16 and common at 32. Printed, and checked.
  for (uint32_t n : {16u, 32u}) {
    const CellConfig config = testing::LoadConfig("two_delta", {n, n, n});
    const Tally t = Check(config, 200, 50, kCorePad, 7 + n);
    std::printf("two_delta at %u per axis: %llu arm cores in 200 cells x 2 robots x 3 arms\n", n,
                static_cast<unsigned long long>(t.arm_cores));
    EXPECT_EQ(t.violations, 0u) << n;
    if (n == 32) {
      EXPECT_GT(t.arm_cores, 0u);
    }
  }
}

TEST(CoreBodiesTest, NegativeControlTooLargeCoresAreCaught) {
  // Cores grown by 1 mm must escape their bodies somewhere: the check can fail.
  const CellConfig tools = testing::LoadConfig("three_delta_line", {16, 16, 16});
  EXPECT_GT(Check(tools, 100, 100, 1e-3, 3).violations, 0u);
  // An arm core keeps half its room in reserve; 5 mm is more than that.
  const CellConfig arms = testing::LoadConfig("two_delta", {32, 32, 32});
  const Tally t = Check(arms, 300, 100, 5e-3, 4);
  ASSERT_GT(t.arm_cores, 0u);
  EXPECT_GT(t.violations, 0u);
}

TEST(CoreBodiesTest, CoresLieInSweptBodies) {
  // core in every body in swept: the swept body of the same cell holds
  // every core corner (a consistency check between the two constructions).
  const CellConfig config = testing::LoadConfig("three_delta_line", {16, 16, 16});
  std::mt19937_64 rng(5);
  int checked = 0;
  for (const RobotConfig& rc : config.robots) {
    const DeltaRobot robot(rc);
    for (int c = 0; c < 100; ++c) {
      const std::array<uint32_t, 3> index = testing::RandomGridCell(config, rng);
      const TcpBox box = GridCellBox(rc, config.grid, index);
      BodySet cores, swept;
      std::array<int, kMaxBodies> body_of{};
      CoreBodies(robot, box, &cores, &body_of);
      SweptBodies(robot, box, SweptOptions{}, &swept);
      for (int j = 0; j < cores.count; ++j) {
        for (const Eigen::Vector3d& corner : cores.body[j].Corners()) {
          EXPECT_TRUE(swept.body[body_of[j]].Contains(corner, 1e-12));
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace ctab
