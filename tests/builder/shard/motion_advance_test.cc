// Conservative advancement (runtime/src/motion_advance.cc) on the exact
// model of every shipped config (and two_delta with a tool):
// - the body speed bounds of (2) and (3) against the bodies' real motion:
//   for random windows of random straight TCP motions of every robot, every
//   corner of every body box, differentiated numerically at points of the
//   window, moves no faster per unit s than the bound. A box's points move
//   with a velocity affine in their box coordinates, so the corners give
//   the fastest point. Also asserted: somewhere the arms come within 10 %
//   of the bound (it is not slack there), so a bound 10 % too small fails.
// - the gap search's early stop (1): on random motions, cut into random
//   stretches as the walk cuts them, ProveFree gives the same answers,
//   proofs, windows and step counts as with every gap searched in full;
//   and so does the motion's shared scratch (the robots' bodies and speed
//   bounds at s = 0 kept for all their pairs) against none.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "builder/swept/pair_plan.h"
#include "common/model/exact_check.h"
#include "runtime/src/motion_advance.h"
#include "tests/builder/build_test_util.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab {
namespace {

struct SpeedCase {
  std::string config;
  bool tools;
};
void PrintTo(const SpeedCase& c, std::ostream* os) { *os << c.config << (c.tools ? "_tools" : ""); }

class MotionAdvanceTest : public ::testing::TestWithParam<SpeedCase> {
 protected:
  CellConfig Config() const {
    CellConfig config = testing::LoadConfig(GetParam().config, {8, 8, 8});
    if (GetParam().tools) {
      for (RobotConfig& r : config.robots) r.tools.push_back({{0.0, 0.0, -0.05}, {0.2, 0.12, 0.05}});
    }
    return config;
  }
};

TEST_P(MotionAdvanceTest, NoBodyPointOutrunsItsBound) {
  const CellConfig config = Config();
  ExactChecker checker(config, {});
  const std::unique_ptr<rt::MotionAdvance> advance = rt::MotionAdvance::Create(checker);
  ASSERT_NE(advance, nullptr);
  testing::SplitMix rng(17);
  constexpr double kWindows[] = {1.0, 0.1, 0.01, 0.001};
  double worst_arm = 0, worst_tool = 0;
  int64_t windows = 0, beaten = 0;
  for (int r = 0; r < checker.robot_count(); ++r) {
    const DeltaRobot& robot = checker.robots()[r];
    const WorkspaceBox& ws = config.robots[r].workspace;
    for (int n = 0; n < 4000; ++n) {
      double p0[3], dp[3];
      for (int k = 0; k < 3; ++k) {
        const double a = ws.min[k] + (ws.max[k] - ws.min[k]) * rng.Uniform();
        const double b = ws.min[k] + (ws.max[k] - ws.min[k]) * rng.Uniform();
        p0[k] = a;
        dp[k] = b - a;
      }
      const double e = kWindows[n % 4];
      double p1[3];
      for (int k = 0; k < 3; ++k) p1[k] = p0[k] + e * dp[k];
      double speed[kMaxBodies];
      if (!advance->BodySpeedsForTesting(r, p0, p1, dp, speed)) continue;  // the cut's case
      ++windows;
      for (int i = 0; i < 8; ++i) {
        const double s = e * (i + rng.Uniform()) / 8;
        const double h = 1e-7 * e;
        BodySet at, next;
        const Eigen::Vector3d d(dp[0], dp[1], dp[2]);
        const Eigen::Vector3d p(p0[0], p0[1], p0[2]);
        ASSERT_TRUE(robot.Bodies(p + s * d, &at));
        ASSERT_TRUE(robot.Bodies(p + (s + h) * d, &next));
        for (int b = 0; b < at.count; ++b) {
          const auto c0 = at.body[b].Corners();
          const auto c1 = next.body[b].Corners();
          double v = 0;
          for (int k = 0; k < 8; ++k) v = std::max(v, (c1[k] - c0[k]).norm() / h);
          // Numerical slack: the difference quotient's curvature term and
          // the bodies' rounding over a step of h.
          if (v > speed[b] * (1 + 1e-4) + 1e-6) ++beaten;
          double& worst = b < 3 ? worst_arm : worst_tool;
          worst = std::max(worst, v / speed[b]);
        }
      }
    }
  }
  std::printf("%s: %lld windows, fastest corner / bound: arms %.3f, tools %.3f\n",
              GetParam().config.c_str(), static_cast<long long>(windows), worst_arm, worst_tool);
  EXPECT_GT(windows, 1000);
  EXPECT_EQ(beaten, 0);
  EXPECT_GT(worst_arm, 0.9);
  if (GetParam().tools) {
    EXPECT_GT(worst_tool, 0.99);
  }
}

// A TCP of robot r drawn uniformly from its workspace.
void RandomTcp(const CellConfig& config, int r, testing::SplitMix* rng, double* p) {
  const WorkspaceBox& ws = config.robots[r].workspace;
  for (int k = 0; k < 3; ++k) p[k] = ws.min[k] + (ws.max[k] - ws.min[k]) * rng->Uniform();
}

TEST_P(MotionAdvanceTest, EarlyStopChangesNothing) {
  const CellConfig config = Config();
  std::vector<RobotPair> pairs;
  const int n = static_cast<int>(config.robots.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) pairs.push_back({a, b});
  }
  ExactChecker checker(config, pairs);
  const std::unique_ptr<rt::MotionAdvance> advance = rt::MotionAdvance::Create(checker);
  ASSERT_NE(advance, nullptr);
  testing::SplitMix rng(23);
  int64_t calls = 0, proven = 0, differ = 0, steps = 0;
  for (int m = 0; m < 600; ++m) {
    std::vector<double> from(3 * n), to(3 * n);
    for (int r = 0; r < n; ++r) {
      RandomTcp(config, r, &rng, &from[3 * r]);
      RandomTcp(config, r, &rng, &to[3 * r]);
      if (m % 3 == 1) {  // short motions
        for (int k = 0; k < 3; ++k) to[3 * r + k] = from[3 * r + k] + 0.05 * (to[3 * r + k] - from[3 * r + k]);
      }
    }
    const int k = static_cast<int>(rng.Below(static_cast<uint32_t>(pairs.size())));
    // Stretches as the walk hands them over: consecutive, sometimes with
    // gaps between them (free cells), up to s = 1.
    double cuts[5];
    for (double& c : cuts) c = rng.Uniform();
    std::sort(cuts, cuts + 5);
    int left[2] = {rt::kMaxMotionSteps, rt::kMaxMotionSteps};
    rt::AdvanceState state[2];
    for (int v = 0; v < 2; ++v) state[v].steps_left = &left[v];
    bool alive[2] = {true, true};
    for (int c = 0; c <= 5 && alive[0] && alive[1]; c += 2) {
      const double s0 = c == 0 ? 0.0 : cuts[c - 1], s1 = c + 1 < 5 ? cuts[c] : 1.0;
      for (int v = 0; v < 2; ++v) {
        advance->SetFullGapForTesting(v == 1);
        alive[v] = advance->ProveFree(k, from.data(), to.data(), s0, s1, &state[v]);
      }
      ++calls;
      proven += alive[0];
      if (alive[0] != alive[1] || state[0].proven_to != state[1].proven_to ||
          state[0].window != state[1].window || left[0] != left[1]) {
        ++differ;
      }
    }
    steps += rt::kMaxMotionSteps - left[0];
  }
  advance->SetFullGapForTesting(false);
  std::printf("%s: %lld stretches (%lld proven), %lld steps, %lld differ\n",
              GetParam().config.c_str(), static_cast<long long>(calls),
              static_cast<long long>(proven), static_cast<long long>(steps),
              static_cast<long long>(differ));
  EXPECT_EQ(differ, 0);
  EXPECT_GT(proven, 100);
  EXPECT_GT(steps, 2000);
}

// The bodies and speed bounds at s = 0 kept in one MotionScratch for all
// pairs of a motion (motion_advance.h) give what each pair computes
// afresh: every pair of random motions (long and short), proved over
// stretches from s = 0 to random ends and on to 1 as the walk hands them
// over, in turn with one scratch and with none, the same answers, proofs,
// windows and step counts.
TEST_P(MotionAdvanceTest, SharedStartChangesNothing) {
  const CellConfig config = Config();
  std::vector<RobotPair> pairs;
  const int n = static_cast<int>(config.robots.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) pairs.push_back({a, b});
  }
  ExactChecker checker(config, pairs);
  const std::unique_ptr<rt::MotionAdvance> advance = rt::MotionAdvance::Create(checker);
  ASSERT_NE(advance, nullptr);
  testing::SplitMix rng(29);
  const int kp = static_cast<int>(pairs.size());
  int64_t calls = 0, proven = 0, differ = 0;
  for (int m = 0; m < 300; ++m) {
    std::vector<double> from(3 * n), to(3 * n);
    for (int r = 0; r < n; ++r) {
      RandomTcp(config, r, &rng, &from[3 * r]);
      RandomTcp(config, r, &rng, &to[3 * r]);
      if (m % 2 == 1) {  // short motions: most first steps prove the whole window
        for (int k = 0; k < 3; ++k) to[3 * r + k] = from[3 * r + k] + 0.01 * (to[3 * r + k] - from[3 * r + k]);
      }
    }
    // Per pair the end of its first stretch: 1 (the whole motion) or
    // random (another window over [0, e]), then the rest.
    std::vector<double> first(kp);
    for (double& e : first) e = rng.Below(3) == 0 ? rng.Uniform() : 1.0;
    rt::MotionScratch shared;
    int left[2] = {rt::kMaxMotionSteps, rt::kMaxMotionSteps};  // per motion, as the walk
    for (int k = 0; k < kp; ++k) {
      rt::AdvanceState state[2];
      state[0].scratch = &shared;
      bool alive[2];
      for (int v = 0; v < 2; ++v) {
        state[v].steps_left = &left[v];
        alive[v] = advance->ProveFree(k, from.data(), to.data(), 0.0, first[k], &state[v]);
        if (alive[v] && first[k] < 1.0) {
          alive[v] = advance->ProveFree(k, from.data(), to.data(), first[k], 1.0, &state[v]);
        }
      }
      ++calls;
      proven += alive[0];
      if (alive[0] != alive[1] || state[0].proven_to != state[1].proven_to ||
          state[0].window != state[1].window || left[0] != left[1]) {
        ++differ;
      }
    }
  }
  std::printf("%s: %lld pair proofs (%lld proven), %lld differ\n", GetParam().config.c_str(),
              static_cast<long long>(calls), static_cast<long long>(proven),
              static_cast<long long>(differ));
  EXPECT_EQ(differ, 0);
  EXPECT_GT(proven, 100);
}

INSTANTIATE_TEST_SUITE_P(Configs, MotionAdvanceTest,
                         ::testing::Values(SpeedCase{"two_delta", false},
                                           SpeedCase{"three_delta_line", false},
                                           SpeedCase{"four_delta_conveyor", false},
                                           SpeedCase{"two_delta", true}),
                         [](const auto& info) {
                           return info.param.config + (info.param.tools ? "_tools" : "");
                         });

}  // namespace
}  // namespace ctab
