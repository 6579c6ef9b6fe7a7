// FastObbOverlap must be ObbOverlap exactly (it decides the table): the same
// boolean on random boxes, on boxes placed within a few ulps of the contact
// distance (where any change of arithmetic would show), and on degenerate
// boxes (parallel axes, zero extents, NaN).
#include "builder/sample/fast_sat.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "builder/sample/fast_sat_lanes.h"
#include "common/model/obb.h"
#include "common/model/sat.h"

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

// ---- The lanes kernels (fast_sat_lanes.h) -----------------------------------

// Per lane, what every kernel must return: bit l iff active, the AABBs
// overlap and the model's own SAT (ObbOverlap, not FastObbOverlap) does.
uint32_t LanesWant(const Obb& a, const Aabb& a_box, const Obb* b, const Aabb* b_box,
                   uint32_t active) {
  uint32_t out = 0;
  for (int l = 0; l < kLanes; ++l) {
    if (((active >> l) & 1u) != 0 && a_box.Overlaps(b_box[l]) && ObbOverlap(a, b[l])) {
      out |= 1u << l;
    }
  }
  return out;
}

// The kernels the tests run: the scalar one always, the others where the
// CPU has them (a kernel this CPU lacks is reported, not silently passed).
std::vector<LanesKernel> KernelsHere() {
  std::vector<LanesKernel> out;
  for (LanesKernel k : {LanesKernel::kScalar, LanesKernel::kAvx512, LanesKernel::kAvx2}) {
    if (LanesKernelSupported(k)) {
      out.push_back(k);
    } else {
      std::printf("lanes kernel %d not supported by this CPU: not tested\n", static_cast<int>(k));
    }
  }
  return out;
}

// Random boxes in lanes, with their AABBs either the padded bounds (as
// RobotCells stores them) or shifted (so the AABB filter decides some
// lanes on its own), random active masks: every kernel returns the bits
// LanesWant computes lane by lane, for the OBB and the AABB-only calls.
TEST(FastSatLanesTest, EveryKernelAgreesOnRandomBoxes) {
  for (LanesKernel kernel : KernelsHere()) {
    SCOPED_TRACE("kernel " + std::to_string(static_cast<int>(kernel)));
    const ObbLanesFn obb = ObbLanesFor(kernel);
    const AabbLanesFn aabb = AabbLanesFor(kernel);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    int hit_lanes = 0, miss_lanes = 0;
    constexpr int kDraws = 100000;
    for (int it = 0; it < kDraws; ++it) {
      const Obb a = RandomBox(rng, 1.0);
      Aabb a_box = BoundsOf(a);
      if (it % 7 == 0) a_box.lo.x() += u(rng);
      Obb b[kLanes];
      Aabb b_box[kLanes];
      ObbLanes lanes;
      for (int l = 0; l < kLanes; ++l) {
        b[l] = RandomBox(rng, 1.0);
        b_box[l] = BoundsOf(b[l]);
        if ((it + l) % 5 == 0) b_box[l].hi[l % 3] += u(rng);
        lanes.Set(l, b[l], b_box[l]);
      }
      const uint32_t active = it % 3 == 0 ? 0xffu : static_cast<uint32_t>(rng() & 0xffu);
      const uint32_t want = LanesWant(a, a_box, b, b_box, active);
      ASSERT_EQ(obb(a, a_box, lanes, active), want) << "draw " << it;
      uint32_t want_aabb = 0;
      for (int l = 0; l < kLanes; ++l) {
        if (((active >> l) & 1u) != 0 && a_box.Overlaps(b_box[l])) want_aabb |= 1u << l;
      }
      ASSERT_EQ(aabb(a_box, lanes.bounds, active), want_aabb) << "draw " << it;
      hit_lanes += __builtin_popcount(want);
      miss_lanes += __builtin_popcount(active & ~want);
    }
    // Measured: ~31k overlapping and ~570k separated active lanes.
    EXPECT_GT(hit_lanes, kDraws / 10);
    EXPECT_GT(miss_lanes, kDraws);
  }
}

// Eight lanes at eight consecutive doubles of the slide distance around the
// contact found by bisection (as AgreesAtTheContactDistance): a kernel that
// fused a multiply and an add, or reassociated a sum, flips lanes here.
// AABBs are unbounded so that only the SAT decides.
TEST(FastSatLanesTest, EveryKernelAgreesAtTheContactDistance) {
  Aabb all;
  all.lo = Eigen::Vector3d::Constant(-1e300);
  all.hi = Eigen::Vector3d::Constant(1e300);
  for (LanesKernel kernel : KernelsHere()) {
    SCOPED_TRACE("kernel " + std::to_string(static_cast<int>(kernel)));
    const ObbLanesFn obb = ObbLanesFor(kernel);
    std::mt19937_64 rng(19);
    int flips = 0;
    for (int it = 0; it < 3000; ++it) {
      const Obb a = RandomBox(rng, 1.0);
      Obb b = RandomBox(rng, 1.0);
      const Eigen::Vector3d dir = RandomRotation(rng).col(0);
      if (it % 3 == 0) b.axes = a.axes;
      if (it % 5 == 0) b.half[1] = b.half[2] = 0.0;
      double lo = 0.0, hi = 10.0;
      for (int s = 0; s < 200; ++s) {
        const double mid = 0.5 * (lo + hi);
        b.center = a.center + mid * dir;
        (ObbOverlap(a, b) ? lo : hi) = mid;
      }
      double t = lo;
      for (int s = 0; s < 32; ++s) t = std::nextafter(t, 0.0);
      for (int group = 0; group < 8; ++group) {
        ObbLanes lanes;
        Obb bl[kLanes];
        Aabb boxes[kLanes];
        for (int l = 0; l < kLanes; ++l, t = std::nextafter(t, 20.0)) {
          bl[l] = b;
          bl[l].center = a.center + t * dir;
          boxes[l] = all;
          lanes.Set(l, bl[l], all);
        }
        const uint32_t want = LanesWant(a, all, bl, boxes, 0xffu);
        ASSERT_EQ(obb(a, all, lanes, 0xffu), want) << "case " << it << " group " << group;
        if (want != 0 && want != 0xffu) ++flips;
      }
    }
    EXPECT_GT(flips, 1000);  // the lanes really straddled the contact
  }
}

// Degenerate lanes: a point on a segment's end and just past it, zero
// extents, and NaN (which the SAT calls an overlap, and the AABB test, as
// every comparison with NaN is false, a miss).
TEST(FastSatLanesTest, EveryKernelAgreesOnDegenerateBoxes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Obb a;
  a.half = Eigen::Vector3d(0.5, 0.0, 0.0);
  Aabb all;
  all.lo = Eigen::Vector3d::Constant(-1e300);
  all.hi = Eigen::Vector3d::Constant(1e300);
  Obb b[kLanes];
  Aabb boxes[kLanes];
  const double xs[kLanes] = {0.5, std::nextafter(0.5 + 2e-12, 1.0), 0.6, nan, -0.5, 0.0, 1e-300,
                             1.0};
  ObbLanes lanes;
  for (int l = 0; l < kLanes; ++l) {
    b[l].half.setZero();
    b[l].center = Eigen::Vector3d(xs[l], 0.0, 0.0);
    boxes[l] = l == 7 ? BoundsOf(b[l]) : all;  // lane 7: AABBs apart
    lanes.Set(l, b[l], boxes[l]);
  }
  Aabb nan_box = all;
  nan_box.lo.y() = nan;
  for (LanesKernel kernel : KernelsHere()) {
    SCOPED_TRACE("kernel " + std::to_string(static_cast<int>(kernel)));
    const uint32_t want = LanesWant(a, BoundsOf(a), b, boxes, 0xffu);
    EXPECT_EQ(ObbLanesFor(kernel)(a, BoundsOf(a), lanes, 0xffu), want);
    EXPECT_EQ(want & 0x0fu, 0x09u);  // lanes 0 and 3 (NaN) overlap, 1 and 2 do not
    EXPECT_EQ(ObbLanesFor(kernel)(a, nan_box, lanes, 0xffu), 0u);
    EXPECT_EQ(AabbLanesFor(kernel)(nan_box, lanes.bounds, 0xffu), 0u);
  }
}

}  // namespace
}  // namespace ctab
