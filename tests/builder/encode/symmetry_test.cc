// Tests for builder/encode/symmetry: the fold decision on a table of mounts,
// yaws, workspaces and tools, and a numeric property check that the exact
// model really is mirror-symmetric whenever DecideFold says fold.
#include "builder/encode/symmetry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"

namespace ctab {
namespace {

CellConfig TwoDelta() {
  Result<CellConfig> c = LoadCellConfig(std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.value();
}

double Deg(double d) { return d * std::numbers::pi / 180.0; }

struct FoldCase {
  const char* name;
  std::function<void(CellConfig*)> edit;
  bool fold;
};

const FoldCase kFoldCases[] = {
    {"side_by_side_x_yaw0", [](CellConfig*) {}, true},
    {"offset_in_y", [](CellConfig* c) { c->robots[1].mount.position[1] = 0.05; }, false},
    {"yaw90_both_mounts_along_world_y",
     [](CellConfig* c) {
       c->robots[0].mount.yaw = Deg(90);
       c->robots[1].mount.yaw = Deg(90);
       c->robots[1].mount.position = {0.0, 0.70, 0.0};
     },
     true},
    {"yaw90_both_mounts_along_world_x",  // planes parallel but distinct
     [](CellConfig* c) {
       c->robots[0].mount.yaw = Deg(90);
       c->robots[1].mount.yaw = Deg(90);
     },
     false},
    {"yaw180_one_robot", [](CellConfig* c) { c->robots[1].mount.yaw = Deg(180); }, true},
    {"yaw_minus180_one_robot", [](CellConfig* c) { c->robots[0].mount.yaw = Deg(-180); }, true},
    {"yaw30_one_robot", [](CellConfig* c) { c->robots[1].mount.yaw = Deg(30); }, false},
    {"yaw120_one_robot",  // the robot itself is 120-degree symmetric, but not the pair's mirror
     [](CellConfig* c) { c->robots[1].mount.yaw = Deg(120); }, false},
    {"different_heights", [](CellConfig* c) { c->robots[1].mount.position[2] = 0.3; }, true},
    {"diagonal_yaw45_in_plane",
     [](CellConfig* c) {
       c->robots[0].mount.yaw = Deg(45);
       c->robots[1].mount.yaw = Deg(225);
       c->robots[1].mount.position = {0.7 * std::cos(Deg(45)), 0.7 * std::sin(Deg(45)), 0.0};
     },
     true},
    {"asymmetric_workspace_y",
     [](CellConfig* c) {
       c->robots[1].workspace.min[1] = -0.4, c->robots[1].workspace.max[1] = 0.3;
     },
     false},
    {"asymmetric_grid_shifted_workspace",  // same width, boundaries shifted by one cell
     [](CellConfig* c) {
       c->robots[0].workspace.min[1] = -0.45, c->robots[0].workspace.max[1] = 0.35;
     },
     false},
    {"symmetric_tool_on_axis",
     [](CellConfig* c) {
       c->robots[0].tools = {ToolBox{{0.0, 0.0, -0.04}, {0.07, 0.05, 0.04}}};
     },
     true},
    {"symmetric_tool_pair",
     [](CellConfig* c) {
       c->robots[0].tools = {ToolBox{{0.02, 0.05, -0.04}, {0.03, 0.02, 0.04}},
                             ToolBox{{0.02, -0.05, -0.04}, {0.03, 0.02, 0.04}}};
     },
     true},
    {"asymmetric_tool",
     [](CellConfig* c) {
       c->robots[1].tools = {ToolBox{{0.0, 0.03, -0.04}, {0.05, 0.05, 0.04}}};
     },
     false},
    {"asymmetric_tool_pair_sizes",
     [](CellConfig* c) {
       c->robots[1].tools = {ToolBox{{0.0, 0.05, -0.04}, {0.03, 0.02, 0.04}},
                             ToolBox{{0.0, -0.05, -0.04}, {0.03, 0.03, 0.04}}};
     },
     false},
};

class FoldCases : public ::testing::TestWithParam<FoldCase> {};

TEST_P(FoldCases, Decision) {
  CellConfig c = TwoDelta();
  GetParam().edit(&c);
  const FoldDecision d = DecideFold(c, 0, 1);
  EXPECT_EQ(d.fold, GetParam().fold) << d.reason;
  EXPECT_FALSE(d.reason.empty());
}

INSTANTIATE_TEST_SUITE_P(All, FoldCases, ::testing::ValuesIn(kFoldCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Symmetry, DecisionDoesNotDependOnRobotOrder) {
  for (const FoldCase& k : kFoldCases) {
    CellConfig c = TwoDelta();
    k.edit(&c);
    EXPECT_EQ(DecideFold(c, 0, 1).fold, DecideFold(c, 1, 0).fold) << k.name;
  }
}

// For random configs DecideFold accepts, the exact model must give the same
// answer at (p_a, p_b) and at the mirrored TCPs; for configs it rejects, we
// expect (and check) that some mirrored pair disagrees, which shows the
// property test can fail.
TEST(Symmetry, ExactModelIsMirrorSymmetricWhenFolded) {
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int configs = 0;
  for (int trial = 0; trial < 12; ++trial) {
    CellConfig c = TwoDelta();
    const double yaw = Deg(360.0 * u(rng));
    const double sep = 0.55 + 0.3 * u(rng);
    c.robots[0].mount = Mount{{0.1, -0.2, 0.0}, yaw};
    c.robots[1].mount =
        Mount{{0.1 + sep * std::cos(yaw), -0.2 + sep * std::sin(yaw), 0.02 * u(rng)},
              trial % 2 == 0 ? yaw : yaw + std::numbers::pi};
    const double cy = 0.04 * u(rng);
    c.robots[0].tools = {ToolBox{{0.01, cy, -0.04}, {0.04, 0.03, 0.04}},
                         ToolBox{{0.01, -cy, -0.04}, {0.04, 0.03, 0.04}}};
    c.robots[1].tools = {ToolBox{{0.0, 0.0, -0.05}, {0.08, 0.06, 0.05}}};
    ASSERT_TRUE(DecideFold(c, 0, 1).fold) << DecideFold(c, 0, 1).reason;
    const ExactChecker checker = MakeExactChecker(c);
    ASSERT_EQ(checker.pairs().size(), 1u);
    int collisions = 0;
    for (int q = 0; q < 20000; ++q) {
      double tcp[6], mir[6];
      for (int r = 0; r < 2; ++r) {
        for (int a = 0; a < 3; ++a) {
          const WorkspaceBox& w = c.robots[r].workspace;
          tcp[3 * r + a] = w.min[a] + (w.max[a] - w.min[a]) * u(rng);
          mir[3 * r + a] = a == 1 ? -tcp[3 * r + a] : tcp[3 * r + a];
        }
      }
      const bool hit = checker.PairCollides(0, tcp);
      collisions += hit;
      ASSERT_EQ(hit, checker.PairCollides(0, mir)) << "trial " << trial << " query " << q;
    }
    EXPECT_GT(collisions, 50) << "trial " << trial << ": too few collisions to test anything";
    ++configs;
  }
  EXPECT_EQ(configs, 12);
}

TEST(Symmetry, RejectedConfigIsReallyAsymmetric) {
  CellConfig c = TwoDelta();
  c.robots[1].mount.yaw = Deg(30);
  ASSERT_FALSE(DecideFold(c, 0, 1).fold);
  const ExactChecker checker = MakeExactChecker(c);
  ASSERT_EQ(checker.pairs().size(), 1u);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int disagree = 0;
  for (int q = 0; q < 50000; ++q) {
    double tcp[6], mir[6];
    for (int r = 0; r < 2; ++r) {
      for (int a = 0; a < 3; ++a) {
        const WorkspaceBox& w = c.robots[r].workspace;
        tcp[3 * r + a] = w.min[a] + (w.max[a] - w.min[a]) * u(rng);
        mir[3 * r + a] = a == 1 ? -tcp[3 * r + a] : tcp[3 * r + a];
      }
    }
    disagree += checker.PairCollides(0, tcp) != checker.PairCollides(0, mir);
  }
  EXPECT_GT(disagree, 0);
}

}  // namespace
}  // namespace ctab
