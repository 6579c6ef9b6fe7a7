// Delta3 inverse kinematics and bodies (docs/cell-model.md Sections 2 and 3), checked
// against properties the formulas must satisfy and an independent
// numerical solver, not against numbers the implementation produced.
#include "common/model/delta_robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "model_test_util.h"

namespace ctab {
namespace {

using testing::LoadShipped;

RobotConfig TwoDeltaLeft() {
  RobotConfig r;
  r.name = "left";
  r.kind = "delta3";
  r.geometry = {0.200, 0.350, 0.800, 0.060, 0.100, 0.012};
  r.workspace = {{-0.40, -0.40, -0.80}, {0.40, 0.40, -0.55}};
  return r;
}

// Independent solver: scans the elbow circle for roots of
// f(th) = |P - E(th)|^2 - L^2, refines each by bisection, and returns the
// root whose elbow lies farthest out along e_i (the elbow-out branch).
bool SolveNumerically(const DeltaRobot& robot, int i, const Eigen::Vector3d& p, double* theta) {
  const double L = robot.config().geometry.lower_arm;
  const Eigen::Vector3d P = p + robot.config().geometry.plate_radius * robot.e(i);
  auto f = [&](double th) { return (P - robot.Elbow_B(i, th)).squaredNorm() - L * L; };
  constexpr int kSteps = 20000;
  bool found = false;
  double best_out = -1e300;
  for (int s = 0; s < kSteps; ++s) {
    double a = -std::numbers::pi + 2 * std::numbers::pi * s / kSteps;
    double b = -std::numbers::pi + 2 * std::numbers::pi * (s + 1) / kSteps;
    if ((f(a) > 0) == (f(b) > 0)) continue;
    for (int it = 0; it < 200; ++it) {
      const double m = 0.5 * (a + b);
      ((f(m) > 0) == (f(a) > 0) ? a : b) = m;
    }
    const double th = 0.5 * (a + b);
    const double out = robot.Elbow_B(i, th).dot(robot.e(i));
    if (out > best_out) {
      best_out = out;
      *theta = th;
      found = true;
    }
  }
  return found;
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2 * std::numbers::pi); }

TEST(DeltaRobotTest, CentreOfTheWorkspaceByHand) {
  // p = (0, 0, -0.7): d = (-0.14) e + (-0.7) z for every arm, a = -0.14,
  // b = -0.7, |d|^2 = 0.5096, K = (0.5096 + 0.1225 - 0.64) / 0.7
  // = -0.0112857142857, rho = 0.71386273190..., th = -atan2(-0.7, -0.14)
  // - acos(K / rho) = 1.76819188664 - 1.58660644...: worked out on paper.
  const DeltaRobot robot(TwoDeltaLeft());
  Eigen::Vector3d th;
  ASSERT_TRUE(robot.InverseKinematics(Eigen::Vector3d(0, 0, -0.7), &th));
  const double K = (0.5096 + 0.1225 - 0.64) / 0.7;
  const double expected = (std::numbers::pi - std::atan(5.0)) - std::acos(K / std::sqrt(0.5096));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(th[i], expected, 1e-12);
  EXPECT_NEAR(expected, 0.1815854, 1e-6);  // the hand value
}

struct NamedPoint {
  const char* name;
  Eigen::Vector3d p;
};

TEST(DeltaRobotTest, KnownPointsMatchAnIndependentSolver) {
  const NamedPoint kPoints[] = {
      {"centre", {0, 0, -0.7}},
      {"top centre", {0, 0, -0.55}},
      {"bottom centre", {0, 0, -0.8}},
      {"corner +x+y top", {0.4, 0.4, -0.55}},
      {"corner -x-y bottom", {-0.4, -0.4, -0.8}},
      {"corner +x-y bottom", {0.4, -0.4, -0.8}},
      {"corner -x+y top", {-0.4, 0.4, -0.55}},
      {"on arm 0 axis", {0.3, 0, -0.65}},
      {"behind arm 0", {-0.35, 0.0, -0.7}},
      {"off axis", {0.123, -0.287, -0.611}},
  };
  const DeltaRobot robot(TwoDeltaLeft());
  for (const NamedPoint& np : kPoints) {
    Eigen::Vector3d th;
    ASSERT_TRUE(robot.InverseKinematics(np.p, &th)) << np.name;
    for (int i = 0; i < 3; ++i) {
      double ref = 0;
      ASSERT_TRUE(SolveNumerically(robot, i, np.p, &ref)) << np.name << " arm " << i;
      EXPECT_NEAR(AngleDiff(th[i], ref), 0.0, 1e-9) << np.name << " arm " << i;
    }
  }
}

TEST(DeltaRobotTest, SymmetricPointsGiveEqualAngles) {
  // On the z axis every arm sees the same geometry; rotating p by 120
  // degrees permutes the arms.
  const DeltaRobot robot(TwoDeltaLeft());
  Eigen::Vector3d th, th_rot;
  const Eigen::Vector3d p(0.17, -0.09, -0.66);
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(2 * std::numbers::pi / 3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ASSERT_TRUE(robot.InverseKinematics(p, &th));
  ASSERT_TRUE(robot.InverseKinematics(rot * p, &th_rot));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(AngleDiff(th_rot[(i + 1) % 3], th[i]), 0.0, 1e-12);
}

TEST(DeltaRobotTest, ReachabilityBoundaryOnTheAxis) {
  // On the z axis, |d| = l1 + l2 (stretched) and |d| = l2 - l1 (folded) are
  // the boundaries: d = (-0.14, 0, z) in (e, t, z), so
  // z = -sqrt(1.15^2 - 0.14^2) and z = -sqrt(0.45^2 - 0.14^2).
  const DeltaRobot robot(TwoDeltaLeft());
  Eigen::Vector3d th;
  const double z_low = -std::sqrt(1.15 * 1.15 - 0.14 * 0.14);
  const double z_high = -std::sqrt(0.45 * 0.45 - 0.14 * 0.14);
  EXPECT_TRUE(robot.InverseKinematics(Eigen::Vector3d(0, 0, z_low + 1e-9), &th));
  EXPECT_FALSE(robot.InverseKinematics(Eigen::Vector3d(0, 0, z_low - 1e-9), &th));
  EXPECT_TRUE(robot.InverseKinematics(Eigen::Vector3d(0, 0, z_high - 1e-9), &th));
  EXPECT_FALSE(robot.InverseKinematics(Eigen::Vector3d(0, 0, z_high + 1e-9), &th));
  // Stretched: the elbow lies on the segment A -> P (th = -atan2(b, a)).
  ASSERT_TRUE(robot.InverseKinematics(Eigen::Vector3d(0, 0, z_low + 1e-12), &th));
  const Eigen::Vector3d E = robot.Elbow_B(0, th[0]);
  const Eigen::Vector3d A = robot.actuator_point_B(0);
  const Eigen::Vector3d P = Eigen::Vector3d(0, 0, z_low) + 0.06 * robot.e(0);
  EXPECT_NEAR((E - A).normalized().dot((P - A).normalized()), 1.0, 1e-6);
  // NaN is never reachable.
  EXPECT_FALSE(robot.InverseKinematics(Eigen::Vector3d(std::nan(""), 0, -0.7), &th));
  // Far away.
  EXPECT_FALSE(robot.InverseKinematics(Eigen::Vector3d(2.0, 0, -0.7), &th));
}

TEST(DeltaRobotTest, ReachabilityMatchesTheSpecInequalityOnRandomPoints) {
  // |K| <= rho computed independently here, on points around the boundary.
  const DeltaRobot robot(TwoDeltaLeft());
  const DeltaGeometry& g = robot.config().geometry;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.3, 1.3);
  int reachable = 0, unreachable = 0;
  for (int s = 0; s < 20000; ++s) {
    const Eigen::Vector3d p(u(rng), u(rng), -std::abs(u(rng)));
    bool expect = true;
    double margin = 1e300;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = p + g.plate_radius * robot.e(i) - robot.actuator_point_B(i);
      const double rho = std::hypot(d.dot(robot.e(i)), d.z());
      const double K = (d.squaredNorm() + g.upper_arm * g.upper_arm - g.lower_arm * g.lower_arm) /
                       (2 * g.upper_arm);
      expect = expect && std::abs(K) <= rho;
      margin = std::min(margin, std::abs(rho - std::abs(K)));
    }
    if (margin < 1e-12) continue;  // too close to call in floating point
    Eigen::Vector3d th;
    EXPECT_EQ(robot.InverseKinematics(p, &th), expect) << p.transpose();
    (expect ? reachable : unreachable)++;
  }
  EXPECT_GT(reachable, 1000);
  EXPECT_GT(unreachable, 1000);
}

TEST(DeltaRobotTest, ClosureOnRandomReachablePoints) {
  // For every shipped robot: |E_i - P_i| = lower_arm, |E_i - A_i| =
  // upper_arm, and E_i lies in the arm plane (E_i - A_i orthogonal to t_i).
  for (const std::string& name : testing::ShippedConfigNames()) {
    const CellConfig config = LoadShipped(name);
    for (const RobotConfig& rc : config.robots) {
      const DeltaRobot robot(rc);
      const DeltaGeometry& g = rc.geometry;
      std::mt19937_64 rng(11);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int s = 0; s < 20000; ++s) {
        Eigen::Vector3d p;
        for (int k = 0; k < 3; ++k)
          p[k] = rc.workspace.min[k] + (rc.workspace.max[k] - rc.workspace.min[k]) * u(rng);
        Eigen::Vector3d th;
        ASSERT_TRUE(robot.InverseKinematics(p, &th)) << name << " " << p.transpose();
        BodySet bodies;
        ASSERT_TRUE(robot.Bodies_B(p, &bodies));
        for (int i = 0; i < 3; ++i) {
          // Bodies_B computes the elbow without atan2/acos: the same point.
          const Eigen::Vector3d centre =
              0.5 * (robot.Elbow_B(i, th[i]) + p + g.plate_radius * robot.e(i));
          ASSERT_NEAR((bodies.body[i].center - centre).norm(), 0.0, 1e-12);
        }
        for (int i = 0; i < 3; ++i) {
          const Eigen::Vector3d E = robot.Elbow_B(i, th[i]);
          const Eigen::Vector3d P = p + g.plate_radius * robot.e(i);
          ASSERT_NEAR((E - P).norm(), g.lower_arm, 1e-12);
          ASSERT_NEAR((E - robot.actuator_point_B(i)).norm(), g.upper_arm, 1e-12);
          ASSERT_NEAR((E - robot.actuator_point_B(i)).dot(robot.t(i)), 0.0, 1e-12);
          // Elbow-out: the elbow is farther out along e_i than the other root.
          const Eigen::Vector3d d = P - robot.actuator_point_B(i);
          const double other =
              -std::atan2(d.z(), d.dot(robot.e(i))) +
              std::acos(std::clamp(
                  (d.squaredNorm() + g.upper_arm * g.upper_arm - g.lower_arm * g.lower_arm) /
                      (2 * g.upper_arm * std::hypot(d.dot(robot.e(i)), d.z())),
                  -1.0, 1.0));
          EXPECT_GE(E.dot(robot.e(i)), robot.Elbow_B(i, other).dot(robot.e(i)) - 1e-12);
        }
      }
    }
  }
}

// Points on (and in) the rods of arm i at p: the spec's segments
// E +- (w/2) t to P +- (w/2) t, each thickened by r (a capsule).
std::vector<Eigen::Vector3d> RodSurfacePoints(const DeltaRobot& robot, int i,
                                              const Eigen::Vector3d& p, std::mt19937_64& rng) {
  const DeltaGeometry& g = robot.config().geometry;
  Eigen::Vector3d th;
  EXPECT_TRUE(robot.InverseKinematics(p, &th));
  const Eigen::Vector3d E = robot.Elbow_B(i, th[i]);
  const Eigen::Vector3d P = p + g.plate_radius * robot.e(i);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> out;
  for (double side : {-1.0, 1.0}) {
    const Eigen::Vector3d offset = side * 0.5 * g.lower_arm_width * robot.t(i);
    for (int s = 0; s < 200; ++s) {
      const double along = s < 100 ? (s % 2) : u(rng);  // half of them on the end caps
      const Eigen::Vector3d dir =
          Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const double rad = s % 3 == 0 ? g.rod_radius * u(rng) : g.rod_radius;
      out.push_back(E + offset + along * (P - E) + rad * dir);
    }
  }
  return out;
}

TEST(DeltaRobotTest, LowerArmBoxContainsBothRodsAndHasOrthonormalAxes) {
  for (const std::string& name : testing::ShippedConfigNames()) {
    const CellConfig config = LoadShipped(name);
    for (const RobotConfig& rc : config.robots) {
      const DeltaRobot robot(rc);
      std::mt19937_64 rng(13);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int s = 0; s < 300; ++s) {
        Eigen::Vector3d p;
        for (int k = 0; k < 3; ++k)
          p[k] = rc.workspace.min[k] + (rc.workspace.max[k] - rc.workspace.min[k]) * u(rng);
        BodySet bodies;
        ASSERT_TRUE(robot.Bodies_B(p, &bodies));
        ASSERT_EQ(bodies.count, 3 + static_cast<int>(rc.tools.size()));
        for (int i = 0; i < 3; ++i) {
          const Obb& box = bodies.body[i];
          EXPECT_LT(
              (box.axes.transpose() * box.axes - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
              1e-12);
          EXPECT_NEAR(box.axes.determinant(), 1.0, 1e-12);  // right-handed
          for (const Eigen::Vector3d& q : RodSurfacePoints(robot, i, p, rng)) {
            // 1e-12: the rod surface points are computed with rounding.
            ASSERT_TRUE(box.Contains(q, 1e-12)) << name << " arm " << i << " p " << p.transpose();
          }
          // Not larger than the spec says: the rods touch the box's faces
          // along n (the rods' radius is the whole half extent).
          EXPECT_DOUBLE_EQ(box.half[2], rc.geometry.rod_radius);
        }
        for (size_t k = 0; k < rc.tools.size(); ++k) {
          const Obb& box = bodies.body[3 + k];
          EXPECT_TRUE(box.axes.isIdentity());
          for (int j = 0; j < 3; ++j) {
            EXPECT_DOUBLE_EQ(box.center[j], p[j] + rc.tools[k].center[j]);
            EXPECT_DOUBLE_EQ(box.half[j], rc.tools[k].half_extents[j]);
          }
        }
      }
    }
  }
}

TEST(DeltaRobotTest, BoxIsTightAroundTheRods) {
  // Along every axis the box's faces are reached by rod points (within 1 mm
  // of sampling), so the box is no larger than it needs to be.
  const DeltaRobot robot(TwoDeltaLeft());
  std::mt19937_64 rng(17);
  const Eigen::Vector3d p(0.21, -0.33, -0.62);
  BodySet bodies;
  ASSERT_TRUE(robot.Bodies_B(p, &bodies));
  for (int i = 0; i < 3; ++i) {
    const Obb& box = bodies.body[i];
    Eigen::Vector3d reach = Eigen::Vector3d::Zero();
    for (int rep = 0; rep < 50; ++rep) {
      for (const Eigen::Vector3d& q : RodSurfacePoints(robot, i, p, rng)) {
        reach = reach.cwiseMax((box.axes.transpose() * (q - box.center)).cwiseAbs());
      }
    }
    for (int j = 0; j < 3; ++j)
      EXPECT_GT(reach[j], box.half[j] - 1e-3) << "arm " << i << " axis " << j;
  }
}

TEST(DeltaRobotTest, MountMapsBodiesToTheWorld) {
  RobotConfig rc = TwoDeltaLeft();
  rc.mount.position = {0.7, -0.2, 1.5};
  rc.mount.yaw = std::numbers::pi / 2;  // B's x is W's y
  rc.tools.push_back(ToolBox{{0.01, 0.02, -0.04}, {0.07, 0.05, 0.04}});
  const DeltaRobot robot(rc);
  const Eigen::Vector3d p(0.1, 0.2, -0.7);
  BodySet in_b, in_w;
  ASSERT_TRUE(robot.Bodies_B(p, &in_b));
  ASSERT_TRUE(robot.Bodies(p, &in_w));
  ASSERT_EQ(in_w.count, 4);
  for (int k = 0; k < in_w.count; ++k) {
    // x_W = position + Rz(90 deg) x_B = position + (-y_B, x_B, z_B).
    const Eigen::Vector3d& c = in_b.body[k].center;
    EXPECT_NEAR(
        (in_w.body[k].center - Eigen::Vector3d(0.7 - c.y(), -0.2 + c.x(), 1.5 + c.z())).norm(), 0.0,
        1e-12);
    EXPECT_NEAR((in_w.body[k].axes.col(0) - Eigen::Vector3d(-in_b.body[k].axes(1, 0),
                                                            in_b.body[k].axes(0, 0),
                                                            in_b.body[k].axes(2, 0)))
                    .norm(),
                0.0, 1e-12);
    EXPECT_EQ(in_w.body[k].half, in_b.body[k].half);
  }
}

}  // namespace
}  // namespace ctab
