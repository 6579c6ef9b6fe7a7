// DeltaReachable against an independent evaluation: the spec's condition
// says "some elbow on the elbow circle of arm i is exactly lower_arm away
// from plate joint P_i". The direct check below finds the min and max of
// |P_i - E_i(theta)| over the circle numerically (dense sampling, then
// golden-section refinement) and asks whether lower_arm lies between them;
// for reachable points it also closes the spec's inverse kinematics.
#include "builder/config/reachability.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace ctab {
namespace {

const double kPi = std::acos(-1.0);
const DeltaGeometry kGeometry{0.200, 0.350, 0.800, 0.060, 0.100, 0.012};

struct V3 {
  double x, y, z;
};
V3 Sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double Norm(V3 a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

// |P_i - E_i(theta)| for arm i.
double Distance(const DeltaGeometry& g, V3 p, int i, double theta) {
  const double phi = i * 2 * kPi / 3;
  V3 e{std::cos(phi), std::sin(phi), 0};
  V3 a{g.base_radius * e.x, g.base_radius * e.y, 0};
  V3 plate{p.x + g.plate_radius * e.x, p.y + g.plate_radius * e.y, p.z};
  V3 elbow{a.x + g.upper_arm * std::cos(theta) * e.x, a.y + g.upper_arm * std::cos(theta) * e.y,
           -g.upper_arm * std::sin(theta)};
  return Norm(Sub(plate, elbow));
}

// Extremum of Distance over theta: sign = +1 for min, -1 for max.
double Extremum(const DeltaGeometry& g, V3 p, int i, double sign) {
  // |P - E(theta)|^2 = C - 2 U rho cos(theta + const): one minimum, one maximum
  // per turn, so a coarse scan finds the right basin and golden section polishes.
  constexpr int kSamples = 180;
  double best = 1e300, best_t = 0;
  for (int k = 0; k < kSamples; ++k) {
    double t = 2 * kPi * k / kSamples;
    double d = sign * Distance(g, p, i, t);
    if (d < best) best = d, best_t = t;
  }
  double lo = best_t - 2 * kPi / kSamples, hi = best_t + 2 * kPi / kSamples;
  const double r = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 100; ++it) {
    double m1 = hi - r * (hi - lo), m2 = lo + r * (hi - lo);
    if (sign * Distance(g, p, i, m1) < sign * Distance(g, p, i, m2))
      hi = m2;
    else
      lo = m1;
  }
  return std::min(best, sign * Distance(g, p, i, (lo + hi) / 2)) * sign;
}

TEST(ReachabilityTest, AgreesWithDirectEvaluationOnRandomPoints) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(-1.2, 1.2), z(-1.3, 0.1);
  // Points whose min/max distance is this close to lower_arm are skipped:
  // the numeric extremum is only good to ~1e-12 m; 1e-9 leaves a margin.
  constexpr double kAmbiguous = 1e-9;
  int reachable = 0, unreachable = 0, skipped = 0;
  for (int n = 0; n < 20000; ++n) {
    V3 p{xy(rng), xy(rng), z(rng)};
    bool direct = true, ambiguous = false;
    for (int i = 0; i < 3; ++i) {
      double dmin = Extremum(kGeometry, p, i, +1), dmax = Extremum(kGeometry, p, i, -1);
      if (std::fabs(dmin - kGeometry.lower_arm) < kAmbiguous ||
          std::fabs(dmax - kGeometry.lower_arm) < kAmbiguous)
        ambiguous = true;
      direct = direct && dmin <= kGeometry.lower_arm && kGeometry.lower_arm <= dmax;
    }
    if (ambiguous) {
      ++skipped;
      continue;
    }
    DeltaReach r = DeltaReachMargin(kGeometry, {p.x, p.y, p.z});
    ASSERT_EQ(r.reachable, direct) << p.x << " " << p.y << " " << p.z;
    ASSERT_EQ(DeltaReachable(kGeometry, {p.x, p.y, p.z}), direct);
    if (direct) {
      ++reachable;
      EXPECT_GE(r.margin, 0.0);
      // The spec's elbow-out angle closes the chain: |P_i - E_i| = lower_arm.
      for (int i = 0; i < 3; ++i) {
        const double phi = i * 2 * kPi / 3;
        const double dx = p.x + (kGeometry.plate_radius - kGeometry.base_radius) * std::cos(phi);
        const double dy = p.y + (kGeometry.plate_radius - kGeometry.base_radius) * std::sin(phi);
        const double a = dx * std::cos(phi) + dy * std::sin(phi), b = p.z;
        const double rho = std::hypot(a, b);
        const double k = (dx * dx + dy * dy + b * b + kGeometry.upper_arm * kGeometry.upper_arm -
                          kGeometry.lower_arm * kGeometry.lower_arm) /
                         (2 * kGeometry.upper_arm);
        const double th = -std::atan2(b, a) - std::acos(std::clamp(k / rho, -1.0, 1.0));
        // 1e-7 m: acos near +-1 loses half the digits (~1.5e-8 rad, times
        // upper_arm ~5e-9 m); a wrong branch or formula is off by centimetres.
        EXPECT_NEAR(Distance(kGeometry, p, i, th), kGeometry.lower_arm, 1e-7);
      }
    } else {
      ++unreachable;
      EXPECT_LT(r.margin, 0.0);
      // The reported arm really fails on its own.
      double dmin = Extremum(kGeometry, p, r.arm, +1), dmax = Extremum(kGeometry, p, r.arm, -1);
      EXPECT_FALSE(dmin <= kGeometry.lower_arm && kGeometry.lower_arm <= dmax) << "arm " << r.arm;
    }
  }
  EXPECT_GT(reachable, 2000);
  EXPECT_GT(unreachable, 2000);
  EXPECT_LT(skipped, 20);
}

// Straight below the base the three arms are alike and the boundary is known
// in closed form: fully stretched, |P - A| = upper + lower; fully folded,
// |P - A| = lower - upper. With r = base_radius - plate_radius, the depth is
// sqrt(reach^2 - r^2). Points 1e-9 m either side must fall either side.
TEST(ReachabilityTest, ConstructedBoundaryPoints) {
  const DeltaGeometry& g = kGeometry;
  const double r = g.base_radius - g.plate_radius;
  const double z_out =
      -std::sqrt((g.upper_arm + g.lower_arm) * (g.upper_arm + g.lower_arm) - r * r);
  const double z_in = -std::sqrt((g.lower_arm - g.upper_arm) * (g.lower_arm - g.upper_arm) - r * r);
  constexpr double kStep = 1e-9;  // far above rounding (~1e-16 m), far below any cell
  EXPECT_TRUE(DeltaReachable(g, {0, 0, z_out + kStep}));
  EXPECT_FALSE(DeltaReachable(g, {0, 0, z_out - kStep}));
  EXPECT_TRUE(DeltaReachable(g, {0, 0, z_in - kStep}));
  EXPECT_FALSE(DeltaReachable(g, {0, 0, z_in + kStep}));
  DeltaReach just_out = DeltaReachMargin(g, {0, 0, z_out - kStep});
  EXPECT_LT(just_out.margin, 0.0);
  EXPECT_GT(just_out.margin, -1e-8);                          // misses by about the step
  EXPECT_EQ(just_out.arm_margin[0], just_out.arm_margin[0]);  // not NaN
  // Off-axis: step the plate joint of arm 0 radially outward past full stretch.
  const double x_edge = -std::sqrt(1.15 * 1.15 - 0.6 * 0.6) - (g.plate_radius - g.base_radius);
  // arm 0: a = x + (plate - base), b = z = -0.6, t-component 0 at y = 0.
  EXPECT_TRUE(DeltaReachMargin(g, {x_edge + kStep, 0, -0.6}).arm_margin[0] >= 0);
  DeltaReach off = DeltaReachMargin(g, {x_edge - kStep, 0, -0.6});
  EXPECT_FALSE(off.reachable);
  EXPECT_EQ(off.arm, 0);
}

TEST(ReachabilityTest, NonFiniteIsUnreachable) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (auto p :
       {std::array<double, 3>{nan, 0, -0.7}, {0, inf, -0.7}, {0, 0, -inf}, {1e200, 0, -0.7}}) {
    DeltaReach r = DeltaReachMargin(kGeometry, p);
    EXPECT_FALSE(r.reachable);
    EXPECT_FALSE(r.margin >= 0);
  }
}

// The interval bound is sound: for random boxes, no point of the box has a
// smaller margin than the bound. (Unsound would let the loader accept a
// workspace with unreachable points.)
TEST(ReachabilityTest, LowerBoundIsSoundOnRandomBoxes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> xy(-1.0, 1.0), z(-1.2, 0.0), size(0.0, 0.3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int tight = 0;
  for (int n = 0; n < 20000; ++n) {
    std::array<double, 3> lo{xy(rng), xy(rng), z(rng)}, hi;
    for (int k = 0; k < 3; ++k) hi[k] = lo[k] + (n % 10 == 0 ? 0.0 : size(rng));  // some points
    const double bound = DeltaMarginLowerBound(kGeometry, lo, hi);
    double worst = std::numeric_limits<double>::infinity();
    for (int m = 0; m < 50; ++m) {
      std::array<double, 3> p;
      for (int k = 0; k < 3; ++k) {
        // Corners half the time: extremes of the box are where bounds get tested.
        double t = m < 8 ? ((m >> k) & 1) : unit(rng);
        p[k] = lo[k] + t * (hi[k] - lo[k]);
      }
      worst = std::min(worst, DeltaReachMargin(kGeometry, p).margin);
    }
    ASSERT_LE(bound, worst) << "box " << lo[0] << " " << lo[1] << " " << lo[2] << " .. " << hi[0]
                            << " " << hi[1] << " " << hi[2];
    if (n % 10 == 0) {
      // A single point: the bound is the margin minus the rounding pad.
      EXPECT_NEAR(bound, worst - kReachRoundingPad, 1e-12);
      ++tight;
    }
  }
  EXPECT_GT(tight, 1000);
}

TEST(ReachabilityTest, ProveBoxReachableOutcomes) {
  // The default workspace: proved.
  BoxReach ok = ProveBoxReachable(kGeometry, {-0.4, -0.4, -0.8}, {0.4, 0.4, -0.55}, 1e-6, 1 << 20);
  EXPECT_EQ(ok.outcome, BoxReach::Outcome::kReachable);
  // Directly below arm 0's actuator axis, the plate joint is closer to the
  // axis than lower_arm - upper_arm: a hole in the reachable set.
  BoxReach bad =
      ProveBoxReachable(kGeometry, {-0.325, -0.3, -0.8}, {0.275, 0.3, -0.435}, 1e-6, 1 << 20);
  ASSERT_EQ(bad.outcome, BoxReach::Outcome::kUnreachable);
  EXPECT_FALSE(DeltaReachable(kGeometry, bad.point));
  EXPECT_GE(bad.point[0], -0.325);
  EXPECT_LE(bad.point[0], 0.275);
  EXPECT_GE(bad.point[2], -0.8);
  EXPECT_LE(bad.point[2], -0.435);
  // Limits reached: the proof gives up (kUndecided) rather than guess. The
  // default workspace needs subdividing (its whole-box bound is negative).
  ASSERT_LT(DeltaMarginLowerBound(kGeometry, {-0.4, -0.4, -0.8}, {0.4, 0.4, -0.55}), 0.0);
  BoxReach no_budget = ProveBoxReachable(kGeometry, {-0.4, -0.4, -0.8}, {0.4, 0.4, -0.55}, 1e-6, 0);
  EXPECT_EQ(no_budget.outcome, BoxReach::Outcome::kUndecided);
  EXPECT_TRUE(DeltaReachable(kGeometry, no_budget.point));
  BoxReach coarse =
      ProveBoxReachable(kGeometry, {-0.4, -0.4, -0.8}, {0.4, 0.4, -0.55}, 1.0, 1 << 20);
  EXPECT_EQ(coarse.outcome, BoxReach::Outcome::kUndecided);
  // Straight below the centre the bound is exact (rho and K both peak at the
  // top), so a segment ending 1e-9 m inside the fully folded limit is proved.
  const double r = kGeometry.base_radius - kGeometry.plate_radius;
  const double fold = kGeometry.lower_arm - kGeometry.upper_arm;
  const double z_in = -std::sqrt(fold * fold - r * r);
  EXPECT_EQ(
      ProveBoxReachable(kGeometry, {0, 0, z_in - 0.01}, {0, 0, z_in - 1e-9}, 1e-6, 1 << 20).outcome,
      BoxReach::Outcome::kReachable);
  // An unreachable sliver 1e-9 m thick, thinner than min_edge: no probe lands
  // in it, but nothing is proved either: kUndecided (the loader rejects it).
  EXPECT_EQ(
      ProveBoxReachable(kGeometry, {0, 0, z_in - 0.01}, {0, 0, z_in + 1e-9}, 1e-6, 1 << 20).outcome,
      BoxReach::Outcome::kUndecided);
  // A thicker one is found.
  BoxReach found =
      ProveBoxReachable(kGeometry, {0, 0, z_in - 0.01}, {0, 0, z_in + 1e-4}, 1e-6, 1 << 20);
  ASSERT_EQ(found.outcome, BoxReach::Outcome::kUnreachable);
  EXPECT_GT(found.point[2], z_in);
}

// Random boxes: whatever the proof says is true of sampled points.
TEST(ReachabilityTest, ProveBoxReachableAgreesWithSampling) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> xy(-0.9, 0.9), z(-1.2, -0.2), size(0.01, 0.4);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int proved = 0, refuted = 0;
  for (int n = 0; n < 2000; ++n) {
    std::array<double, 3> lo{xy(rng), xy(rng), z(rng)}, hi;
    for (int k = 0; k < 3; ++k) hi[k] = lo[k] + size(rng);
    BoxReach b = ProveBoxReachable(kGeometry, lo, hi, 1e-6, 1 << 16);
    if (b.outcome == BoxReach::Outcome::kReachable) {
      ++proved;
      for (int m = 0; m < 200; ++m) {
        std::array<double, 3> p;
        for (int k = 0; k < 3; ++k) p[k] = lo[k] + unit(rng) * (hi[k] - lo[k]);
        ASSERT_TRUE(DeltaReachable(kGeometry, p));
      }
    } else if (b.outcome == BoxReach::Outcome::kUnreachable) {
      ++refuted;
      ASSERT_FALSE(DeltaReachable(kGeometry, b.point));
      for (int k = 0; k < 3; ++k) {
        ASSERT_GE(b.point[k], lo[k]);
        ASSERT_LE(b.point[k], hi[k]);
      }
    }
  }
  EXPECT_GT(proved, 100);
  EXPECT_GT(refuted, 100);
}

TEST(ReachabilityTest, ShippedWorkspaceIsReachableWithMargin) {
  // The default workspace sits well inside the reach: 5 mm on a 1 mm lattice.
  double worst = 1e9;
  for (int i = 0; i <= 80; ++i)
    for (int j = 0; j <= 80; ++j)
      for (int k = 0; k <= 25; ++k)
        worst = std::min(
            worst, DeltaReachMargin(kGeometry, {-0.4 + 0.01 * i, -0.4 + 0.01 * j, -0.8 + 0.01 * k})
                       .margin);
  EXPECT_GT(worst, 0.005);
}

}  // namespace
}  // namespace ctab
