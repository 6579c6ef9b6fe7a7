// FastObbOverlap must be ObbOverlap exactly (it decides the table): the same
// boolean on random boxes, on boxes placed within a few ulps of the contact
// distance (where any change of arithmetic would show), and on degenerate
// boxes (parallel axes, zero extents, NaN).
#include "builder/build/fast_sat.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "builder/model/obb.h"
#include "builder/model/sat.h"

namespace ctab {
namespace {

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

Obb RandomBox(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Obb box;
  box.axes = RandomRotation(rng);
  box.center = scale * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  // Thin arms and cubes alike: extents spread over two orders of magnitude.
  for (int k = 0; k < 3; ++k) box.half[k] = scale * 0.5 * std::pow(10.0, -2.0 * u(rng));
  return box;
}

TEST(FastSatTest, AgreesOnRandomBoxes) {
  std::mt19937_64 rng(7);
  int overlaps = 0, separated = 0;
  constexpr int kDraws = 1000000;
  for (int it = 0; it < kDraws; ++it) {
    const Obb a = RandomBox(rng, 1.0), b = RandomBox(rng, 1.0);
    const bool want = ObbOverlap(a, b);
    ASSERT_EQ(FastObbOverlap(a, b), want) << "draw " << it;
    (want ? overlaps : separated)++;
  }
  // Both outcomes must be well represented for the comparison to mean anything.
  EXPECT_GT(overlaps, kDraws / 20);
  EXPECT_GT(separated, kDraws / 20);
}

// Slides b along a random direction to the contact distance found by
// bisection on ObbOverlap, then compares at that distance and at every
// double within 64 ulps of it: the decisions there hinge on the last bit.
TEST(FastSatTest, AgreesAtTheContactDistance) {
  std::mt19937_64 rng(11);
  int flips = 0;
  for (int it = 0; it < 3000; ++it) {
    const Obb a = RandomBox(rng, 1.0);
    Obb b = RandomBox(rng, 1.0);
    Eigen::Vector3d dir = RandomRotation(rng).col(0);
    if (it % 3 == 0) b.axes = a.axes;              // parallel axes: the epsilon's case
    if (it % 5 == 0) b.half[1] = b.half[2] = 0.0;  // a needle
    double lo = 0.0, hi = 10.0;                    // overlapping at lo, separated at hi
    b.center = a.center + hi * dir;
    ASSERT_FALSE(ObbOverlap(a, b));
    for (int s = 0; s < 200; ++s) {
      const double mid = 0.5 * (lo + hi);
      b.center = a.center + mid * dir;
      (ObbOverlap(a, b) ? lo : hi) = mid;
    }
    double t = lo;
    for (int s = 0; s < 64; ++s) t = std::nextafter(t, 0.0);
    bool last = true;
    for (int s = 0; s < 128; ++s, t = std::nextafter(t, 20.0)) {
      b.center = a.center + t * dir;
      const bool want = ObbOverlap(a, b);
      ASSERT_EQ(FastObbOverlap(a, b), want) << "case " << it << " step " << s;
      if (want != last) ++flips;
      last = want;
    }
  }
  EXPECT_GT(flips, 1000);  // the scan really crossed the contact
}

TEST(FastSatTest, AgreesOnDegenerateBoxes) {
  Obb a, b;
  a.half = Eigen::Vector3d(0.5, 0.0, 0.0);
  b.half = Eigen::Vector3d(0.0, 0.0, 0.0);
  b.center = Eigen::Vector3d(0.5, 0.0, 0.0);  // a point on a segment's end
  EXPECT_EQ(FastObbOverlap(a, b), ObbOverlap(a, b));
  EXPECT_TRUE(FastObbOverlap(a, b));
  b.center.x() = std::nextafter(0.5 + 2e-12, 1.0);
  EXPECT_EQ(FastObbOverlap(a, b), ObbOverlap(a, b));
  b.center.x() = 0.6;
  EXPECT_EQ(FastObbOverlap(a, b), ObbOverlap(a, b));
  EXPECT_FALSE(FastObbOverlap(a, b));
  b.center.x() = std::numeric_limits<double>::quiet_NaN();  // NaN: "overlap", as the SAT
  EXPECT_EQ(FastObbOverlap(a, b), ObbOverlap(a, b));
  EXPECT_TRUE(FastObbOverlap(a, b));
}

// The body-pair masks: OverlappingPairs holds exactly the pairs whose AABBs
// and SAT both say overlap, and AnyBodyPairOverlaps restricted to that mask
// (or to any superset) answers as with every pair, with or without a hint;
// restricted to a mask without the overlapping pairs it answers false.
TEST(FastSatTest, PairMasksKeepTheAnswer) {
  std::mt19937_64 rng(13);
  int hits = 0, misses = 0;
  for (int it = 0; it < 20000; ++it) {
    const int na = 1 + it % 4, nb = 1 + (it / 4) % 4;
    Obb oa[4], ob[4];
    Aabb aa[4], ab[4];
    // Scale 3: bodies of 1 m in a 3 m box, so sets both meet and miss.
    for (int i = 0; i < na; ++i) aa[i] = BoundsOf(oa[i] = RandomBox(rng, 3.0));
    for (int j = 0; j < nb; ++j) ab[j] = BoundsOf(ob[j] = RandomBox(rng, 3.0));
    uint64_t want = 0;
    for (int i = 0; i < na; ++i) {
      for (int j = 0; j < nb; ++j) {
        if (aa[i].Overlaps(ab[j]) && ObbOverlap(oa[i], ob[j])) want |= uint64_t{1} << (i * nb + j);
      }
    }
    const uint64_t mask = OverlappingPairs(oa, aa, na, ob, ab, nb, kAllPairs);
    ASSERT_EQ(mask, want) << "draw " << it;
    const bool any = AnyBodyPairOverlaps(oa, aa, na, ob, ab, nb, nullptr, nullptr);
    ASSERT_EQ(any, want != 0);
    int hint = static_cast<int>(rng() % (na * nb));
    ASSERT_EQ(AnyBodyPairOverlaps(oa, aa, na, ob, ab, nb, nullptr, &hint, mask), any);
    const uint64_t superset = mask | rng();
    ASSERT_EQ(AnyBodyPairOverlaps(oa, aa, na, ob, ab, nb, nullptr, nullptr, superset), any);
    hint = static_cast<int>(rng() % (na * nb));
    ASSERT_FALSE(AnyBodyPairOverlaps(oa, aa, na, ob, ab, nb, nullptr, &hint, ~mask));
    // A restriction of `allowed` restricts the mask the same way.
    const uint64_t some = rng();
    ASSERT_EQ(OverlappingPairs(oa, aa, na, ob, ab, nb, some), mask & some);
    (any ? hits : misses)++;
  }
  EXPECT_GT(hits, 2000);
  EXPECT_GT(misses, 2000);
}

}  // namespace
}  // namespace ctab
