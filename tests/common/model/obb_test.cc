// Obb::Corners, Obb::Contains, BoundsOf and Aabb::Overlaps.
#include "common/model/obb.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace ctab {
namespace {

Obb RotatedBox() {
  Obb box;
  box.center = Eigen::Vector3d(1.0, -2.0, 0.5);
  box.axes = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  box.half = Eigen::Vector3d(0.3, 0.2, 0.1);
  return box;
}

TEST(ObbTest, CornersTakeSignBitsPerAxis) {
  const Obb box = RotatedBox();
  const auto corners = box.Corners();
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d local = box.axes.transpose() * (corners[k] - box.center);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(local[j], (k >> j & 1) ? box.half[j] : -box.half[j], 1e-15) << k << " " << j;
    }
  }
}

TEST(ObbTest, ContainsIsClosedAndHonoursTolerance) {
  const Obb box = RotatedBox();
  const Eigen::Vector3d face = box.center + box.axes.col(0) * box.half[0];
  EXPECT_TRUE(box.Contains(box.center));
  EXPECT_TRUE(box.Contains(face, 1e-15));  // on the face (rounding aside)
  const Eigen::Vector3d out = box.center + box.axes.col(0) * (box.half[0] + 1e-6);
  EXPECT_FALSE(box.Contains(out));
  EXPECT_TRUE(box.Contains(out, 2e-6));
  EXPECT_FALSE(box.Contains(Eigen::Vector3d(std::nan(""), 0, 0), 1e300));
}

TEST(ObbTest, BoundsOfHoldsEveryCornerAndTouchesThem) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n;
  for (int s = 0; s < 1000; ++s) {
    Obb box;
    box.center = Eigen::Vector3d(n(rng), n(rng), n(rng));
    box.axes = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
    box.half = Eigen::Vector3d(std::abs(n(rng)), std::abs(n(rng)), std::abs(n(rng)));
    const Aabb bounds = BoundsOf(box);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const Eigen::Vector3d& c : box.Corners()) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    // The AABB of a box is the AABB of its corners.
    EXPECT_LT((lo - bounds.lo).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((hi - bounds.hi).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ObbTest, AabbOverlapIsClosed) {
  Aabb a, b;
  a.lo = Eigen::Vector3d(0, 0, 0);
  a.hi = Eigen::Vector3d(1, 1, 1);
  b.lo = Eigen::Vector3d(1, 0.5, 0.5);
  b.hi = Eigen::Vector3d(2, 2, 2);
  EXPECT_TRUE(a.Overlaps(b));  // touching
  b.lo.x() = std::nextafter(1.0, 2.0);
  EXPECT_FALSE(a.Overlaps(b));
  Aabb empty;
  EXPECT_TRUE(empty.Empty());
  empty.Extend(a);
  EXPECT_FALSE(empty.Empty());
  EXPECT_EQ(empty.lo, a.lo);
}

}  // namespace
}  // namespace ctab
