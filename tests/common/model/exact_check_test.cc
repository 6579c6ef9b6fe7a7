// The exact checker (docs/cell-model.md Section 4) and pair planning: known answers on
// two_delta argued from geometry, a cross-check of every pair answer with
// fcl::collide on the same boxes, and the reach envelopes of `pairs: auto`.
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/model/sat.h"
#include "fcl_reference.h"
#include "model_test_util.h"

namespace ctab {
namespace {

using testing::LoadShipped;

TEST(ExactCheckTest, SameWorldTcpCollides) {
  // left at B-x 0.35 and right at B-x -0.35 put both TCPs at world
  // (0.35, 0, -0.7); with equal yaw, arm 0 of both robots has the same
  // plate joint P_0, which lies in both lower-arm boxes.
  const ExactChecker checker = MakeExactChecker(LoadShipped("two_delta"));
  ASSERT_EQ(checker.pairs().size(), 1u);
  const double tcp[6] = {0.35, 0, -0.7, -0.35, 0, -0.7};
  BodySet a, b;
  ASSERT_TRUE(checker.robots()[0].Bodies(Eigen::Vector3d(0.35, 0, -0.7), &a));
  ASSERT_TRUE(checker.robots()[1].Bodies(Eigen::Vector3d(-0.35, 0, -0.7), &b));
  const Eigen::Vector3d p0(0.35 + 0.06, 0, -0.7);
  ASSERT_TRUE(a.body[0].Contains(p0, 1e-12));
  ASSERT_TRUE(b.body[0].Contains(p0, 1e-12));
  const ExactAnswer answer = checker.Check(tcp);
  EXPECT_EQ(answer.kind, AnswerKind::kCollision);
  EXPECT_EQ(checker.Format(answer), "collision left-right");
  EXPECT_TRUE(checker.PairCollides(0, tcp));
}

TEST(ExactCheckTest, FarApartIsFreeAndTheAabbsProveIt) {
  const ExactChecker checker = MakeExactChecker(LoadShipped("two_delta"));
  const double tcp[6] = {-0.4, 0, -0.7, 0.4, 0, -0.7};
  BodySet a, b;
  ASSERT_TRUE(checker.robots()[0].Bodies(Eigen::Vector3d(tcp[0], tcp[1], tcp[2]), &a));
  ASSERT_TRUE(checker.robots()[1].Bodies(Eigen::Vector3d(tcp[3], tcp[4], tcp[5]), &b));
  Aabb ea, eb;
  for (int k = 0; k < a.count; ++k) ea.Extend(BoundsOf(a.body[k]));
  for (int k = 0; k < b.count; ++k) eb.Extend(BoundsOf(b.body[k]));
  ASSERT_FALSE(ea.Overlaps(eb));  // an independent, simple proof of "free"
  const ExactAnswer answer = checker.Check(tcp);
  EXPECT_EQ(answer.kind, AnswerKind::kFree);
  EXPECT_EQ(checker.Format(answer), "free");
}

TEST(ExactCheckTest, OutsideAndInvalid) {
  const ExactChecker checker = MakeExactChecker(LoadShipped("two_delta"));
  struct Case {
    const char* name;
    double tcp[6];
    const char* expected;
  };
  const double nan = std::nan("");
  const Case kCases[] = {
      {"left beyond x max", {0.41, 0, -0.7, 0, 0, -0.7}, "outside left"},
      {"right below z min", {0, 0, -0.7, 0, 0, -0.81}, "outside right"},
      {"both outside", {0, 0.5, -0.7, 0, 0, -0.5}, "outside left right"},
      // Closed boxes: exactly on max / min is inside.
      {"on the workspace corners", {0.4, 0.4, -0.55, -0.4, -0.4, -0.8}, nullptr},
      {"one ulp beyond max", {std::nextafter(0.4, 1.0), 0, -0.7, 0, 0, -0.7}, "outside left"},
      {"NaN is invalid, not outside", {nan, 0, -0.7, 0, 0, -0.7}, "invalid non-finite TCP"},
      {"inf is invalid", {0, 0, -0.7, 0, 0, -INFINITY}, "invalid non-finite TCP"},
  };
  for (const Case& c : kCases) {
    const std::string got = checker.Format(checker.Check(c.tcp));
    if (c.expected == nullptr) {
      EXPECT_TRUE(got == "free" || got.rfind("collision", 0) == 0) << c.name << ": " << got;
    } else {
      EXPECT_EQ(got, c.expected) << c.name;
    }
  }
}

TEST(ExactCheckTest, UnreachableInsideTheWorkspaceIsInvalid) {
  // A hand-made config whose workspace reaches beyond the arms (the
  // loader would reject it; the checker must still not crash or say free).
  CellConfig config = LoadShipped("two_delta");
  config.robots[0].workspace.min = {-2, -2, -2};
  config.robots[0].workspace.max = {2, 2, 2};
  const ExactChecker checker = MakeExactChecker(config);
  const double tcp[6] = {1.9, 0, -0.7, 0, 0, -0.7};
  EXPECT_EQ(checker.Format(checker.Check(tcp)), "invalid unreachable left");
}

// Every pair answer agrees with fcl::collide on the same boxes (an
// independent narrowphase), except configurations within 1e-9 of touching.
TEST(ExactCheckTest, PairAnswersMatchFclOnTheSameBoxes) {
  for (const std::string& name : {std::string("two_delta"), std::string("three_delta_line")}) {
    const CellConfig config = LoadShipped(name);
    const ExactChecker checker = MakeExactChecker(config);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int collisions = 0, checks = 0;
    testing::FclBoxes fcl;
    for (int s = 0; s < 20000; ++s) {
      std::vector<double> tcp;
      for (const RobotConfig& r : config.robots) {
        for (int k = 0; k < 3; ++k)
          tcp.push_back(r.workspace.min[k] + (r.workspace.max[k] - r.workspace.min[k]) * u(rng));
      }
      const ExactAnswer answer = checker.Check(tcp.data());
      ASSERT_TRUE(answer.kind == AnswerKind::kFree || answer.kind == AnswerKind::kCollision);
      for (size_t k = 0; k < checker.pairs().size(); ++k) {
        const RobotPair pair = checker.pairs()[k];
        BodySet a, b;
        ASSERT_TRUE(checker.robots()[pair.a].Bodies(Eigen::Vector3d(&tcp[3 * pair.a]), &a));
        ASSERT_TRUE(checker.robots()[pair.b].Bodies(Eigen::Vector3d(&tcp[3 * pair.b]), &b));
        // Reference: fcl::collide on every body pair; configurations whose
        // answer flips when robot b's boxes grow or shrink by 1e-9 are too
        // close to touching to call.
        bool ref = false, grown = false, shrunk = false;
        for (int i = 0; i < a.count; ++i) {
          for (int j = 0; j < b.count; ++j) {
            ref = ref || fcl.Collide(a.body[i], b.body[j]);
            grown = grown || fcl.Collide(a.body[i], b.body[j], 1e-9);
            shrunk = shrunk || fcl.Collide(a.body[i], b.body[j], -1e-9);
          }
        }
        const bool ours = answer.pair_mask >> k & 1;
        ++checks;
        if (ours) ++collisions;
        if (grown == shrunk) {
          EXPECT_EQ(ours, ref) << name << " sample " << s << " pair " << k;
        }
      }
    }
    EXPECT_GT(collisions, 100) << name;
    EXPECT_LT(collisions, checks) << name;
  }
}

TEST(ExactCheckTest, CollisionOfAPairBeyondTheMaskIsStillReported) {
  // 12 robots, all 66 pairs listed: pair (10, 11) is index 65, beyond the
  // 64-bit mask. Only robots 10 and 11 are close, and they collide.
  CellConfig config = LoadShipped("two_delta");
  const RobotConfig base = config.robots[0];
  config.robots.clear();
  for (int r = 0; r < 12; ++r) {
    RobotConfig rc = base;
    rc.name = std::to_string(r);
    rc.name.insert(rc.name.begin(), 'r');  // not "r" + ...: GCC 12 -Wrestrict false positive
    rc.mount.position = {r < 11 ? 3.0 * r : 3.0 * 10 + 0.7, 0.0, 0.0};
    config.robots.push_back(rc);
  }
  config.pairs_auto = false;
  config.pairs.clear();
  for (int a = 0; a < 12; ++a) {
    for (int b = a + 1; b < 12; ++b) config.pairs.emplace_back(a, b);
  }
  const ExactChecker checker = MakeExactChecker(config);
  ASSERT_EQ(checker.pairs().size(), 66u);
  std::vector<double> tcp;
  for (int r = 0; r < 12; ++r) {
    tcp.insert(tcp.end(), {0.0, 0.0, -0.7});
  }
  EXPECT_EQ(checker.Format(checker.Check(tcp.data())), "free");
  tcp[3 * 10] = 0.35;
  tcp[3 * 11] = -0.35;
  const ExactAnswer answer = checker.Check(tcp.data());
  EXPECT_EQ(answer.kind, AnswerKind::kCollision);
  EXPECT_EQ(answer.pair_mask, 0u);
  EXPECT_TRUE(answer.truncated);
  EXPECT_EQ(checker.Format(answer), "collision ...");
}

TEST(ExactCheckTest, ThreeDeltaLineDropsOnlyTheFarPair) {
  const ExactChecker checker = MakeExactChecker(LoadShipped("three_delta_line"));
  ASSERT_EQ(checker.pairs().size(), 2u);
  EXPECT_EQ(checker.pairs()[0].a, 0);
  EXPECT_EQ(checker.pairs()[0].b, 1);
  EXPECT_EQ(checker.pairs()[1].a, 1);
  EXPECT_EQ(checker.pairs()[1].b, 2);
  // The names in answers.
  const double tcp[9] = {0.35, 0, -0.7, -0.35, 0, -0.7, 0, 0, -0.7};
  EXPECT_EQ(checker.Format(checker.Check(tcp)), "collision a-b");
}

TEST(ExactCheckTest, ExplicitPairsAreKeptAsListedInOrder) {
  CellConfig config = LoadShipped("three_delta_line");
  config.pairs_auto = false;
  config.pairs = {{1, 2}, {0, 2}};
  const ExactChecker checker = MakeExactChecker(config);
  ASSERT_EQ(checker.pairs().size(), 2u);
  EXPECT_EQ(checker.pairs()[0].a, 0);  // lexicographic
  EXPECT_EQ(checker.pairs()[0].b, 2);
  EXPECT_EQ(checker.pairs()[1].a, 1);
}

// Moves robot c of three_delta_line to x = gap and asks whether pair (a, c)
// is planned.
bool PairACPlanned(double x) {
  CellConfig config = LoadShipped("three_delta_line");
  config.robots[2].mount.position[0] = x;
  std::vector<DeltaRobot> robots;
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  for (const RobotPair& p : PlanPairs(config, robots)) {
    if (p.a == 0 && p.b == 2) return true;
  }
  return false;
}

TEST(ExactCheckTest, AutoPairsKeepEveryPairThatCanMeetAndDropOnlyProvenOnes) {
  // Find by bisection the mount distance beyond which (a, c) is dropped.
  double lo = 0.7, hi = 1.4;  // kept at 0.7 (like a-b), dropped at 1.4
  ASSERT_TRUE(PairACPlanned(lo));
  ASSERT_FALSE(PairACPlanned(hi));
  for (int it = 0; it < 20; ++it) {
    const double mid = 0.5 * (lo + hi);
    (PairACPlanned(mid) ? lo : hi) = mid;
  }
  // Soundness: slightly beyond the threshold, no sampled configuration of a
  // and c collides (searched where they are closest: a at high x, c at low
  // x), and the closest sampled approach tells how tight the envelope is.
  CellConfig config = LoadShipped("three_delta_line");
  config.robots[2].mount.position[0] = hi;
  config.pairs_auto = false;
  config.pairs = {{0, 2}};
  const ExactChecker checker = MakeExactChecker(config);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int collisions = 0;
  for (int s = 0; s < 100000; ++s) {
    double tcp[9];
    for (int r = 0; r < 3; ++r) {
      const WorkspaceBox& ws = config.robots[r].workspace;
      for (int k = 0; k < 3; ++k) tcp[3 * r + k] = ws.min[k] + (ws.max[k] - ws.min[k]) * u(rng);
    }
    tcp[0] = 0.4 - 0.2 * u(rng) * u(rng);   // a towards +x
    tcp[6] = -0.4 + 0.2 * u(rng) * u(rng);  // c towards -x
    if (checker.PairCollides(0, tcp)) ++collisions;
  }
  EXPECT_EQ(collisions, 0) << "a and c collide beyond the drop threshold " << hi;
  // Tightness: the envelopes are world AABBs, so the best a proven AABB
  // envelope can do is the distance at which the true AABBs of a's and c's
  // bodies (over all TCPs) start to overlap in x. Sample it densely from
  // the exact bodies: the planner's threshold must be at or above it
  // (soundness of the envelope) and not far above (tightness).
  const DeltaRobot robot_a(config.robots[0]), robot_c(config.robots[2]);
  double max_x_a = -1e300, min_x_c = 1e300;  // c relative to its mount
  constexpr int kS = 24;
  for (int s = 0; s < kS * kS * kS; ++s) {
    const WorkspaceBox& ws = config.robots[0].workspace;
    Eigen::Vector3d p;
    const int idx[3] = {s % kS, (s / kS) % kS, s / (kS * kS)};
    for (int k = 0; k < 3; ++k) p[k] = ws.min[k] + (ws.max[k] - ws.min[k]) * idx[k] / (kS - 1);
    BodySet a, c;
    ASSERT_TRUE(robot_a.Bodies(p, &a));
    ASSERT_TRUE(robot_c.Bodies(p, &c));
    for (int b = 0; b < a.count; ++b) max_x_a = std::max(max_x_a, BoundsOf(a.body[b]).hi.x());
    for (int b = 0; b < c.count; ++b) min_x_c = std::min(min_x_c, BoundsOf(c.body[b]).lo.x() - hi);
  }
  const double sampled = max_x_a - min_x_c;
  std::printf("pair (a, c) dropped beyond mount distance %.4f m; sampled AABB contact at %.4f m\n",
              hi, sampled);
  EXPECT_GE(hi, sampled);
  EXPECT_LT(hi - sampled, 0.04);  // measured: 2.2 cm
}

}  // namespace
}  // namespace ctab
