// Our separating axis test against FCL, the independent reference:
// fcl::collide on two fcl::Box objects (FCL's box-box narrowphase, which
// pads its degenerate axes by ~1e-15 only) and fcl::OBB<double>::overlap
// (Gottschalk's test with epsilon 1e-6). One million random pairs plus
// degenerate families. A disagreement is allowed only for pairs within
// 1e-9 of touching, i.e. where the reference itself changes its answer when
// one box grows or shrinks by 1e-9; those are counted and printed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>

#include "common/model/obb.h"
#include "common/model/sat.h"
#include "fcl_reference.h"

namespace ctab {
namespace {

// The band the task allows: pairs this close to touching may disagree.
constexpr double kTouchBand = 1e-9;

using testing::FclBoxes;
using testing::FclObbOverlap;

struct Tally {
  int64_t pairs = 0, overlapping = 0;
  int64_t collide_near = 0, collide_bad = 0;          // ours vs fcl::collide
  int64_t obb_near = 0, obb_eps = 0, obb_bad = 0;     // ours vs fcl::OBB
  int64_t obb_formula_near = 0, obb_formula_bad = 0;  // our code at eps 1e-6 vs fcl::OBB

  void Add(const Tally& o) {
    pairs += o.pairs;
    overlapping += o.overlapping;
    collide_near += o.collide_near;
    collide_bad += o.collide_bad;
    obb_near += o.obb_near;
    obb_eps += o.obb_eps;
    obb_bad += o.obb_bad;
    obb_formula_near += o.obb_formula_near;
    obb_formula_bad += o.obb_formula_bad;
  }
};

class SatVsFcl {
 public:
  void Check(const Obb& a, const Obb& b, Tally* t, const char* family) {
    ++t->pairs;
    const bool ours = ObbOverlap(a, b);
    const bool ours_sym = ObbOverlap(b, a);
    if (ours) ++t->overlapping;
    const bool collide = fcl_.Collide(a, b);
    const bool fcl_obb = FclObbOverlap(a, b);
    // Touching within the band: fcl::collide flips between b grown and b
    // shrunk by 1e-9.
    auto near_touch = [&] {
      return fcl_.Collide(a, b, kTouchBand) != fcl_.Collide(a, b, -kTouchBand);
    };
    if (ours != collide || ours_sym != collide) {
      if (near_touch()) {
        ++t->collide_near;
      } else {
        ++t->collide_bad;
        if (t->collide_bad <= 5) Report("fcl::collide", family, a, b, ours, collide);
      }
    }
    if (ours != fcl_obb) {
      if (near_touch()) {
        ++t->obb_near;
      } else if (fcl_obb && !ours && !collide && ObbOverlapWithEpsilon(a, b, 1e-6, 0.0)) {
        // fcl::OBB's 1e-6 epsilon reports overlap for a gap of up to ~1e-6
        // times the boxes' size; fcl::collide agrees with us that they are
        // apart, and our formula at FCL's epsilon reproduces FCL's answer.
        ++t->obb_eps;
      } else {
        ++t->obb_bad;
        if (t->obb_bad <= 5) Report("fcl::OBB", family, a, b, ours, fcl_obb);
      }
    }
    const bool formula = ObbOverlapWithEpsilon(a, b, 1e-6, 0.0);
    if (formula != fcl_obb) {
      if (FclObbOverlap(a, b, kTouchBand) != FclObbOverlap(a, b, -kTouchBand)) {
        ++t->obb_formula_near;
      } else {
        ++t->obb_formula_bad;
      }
    }
  }

 private:
  static void Report(const char* ref, const char* family, const Obb& a, const Obb& b, bool ours,
                     bool theirs) {
    Eigen::IOFormat f(17);
    std::printf(
        "DISAGREE with %s (%s): ours %d theirs %d\n A c %s h %s\n axes\n%s\n B c %s h %s\n "
        "axes\n%s\n",
        ref, family, ours, theirs, ToString(a.center.transpose()).c_str(),
        ToString(a.half.transpose()).c_str(), ToString(a.axes).c_str(),
        ToString(b.center.transpose()).c_str(), ToString(b.half.transpose()).c_str(),
        ToString(b.axes).c_str());
  }
  template <typename M>
  static std::string ToString(const M& m) {
    std::ostringstream s;
    s << m.format(Eigen::IOFormat(17));
    return s.str();
  }

  FclBoxes fcl_;
};

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// Half extents log-uniform in [1e-3, 1].
Eigen::Vector3d RandomHalf(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> e(-3.0, 0.0);
  return Eigen::Vector3d(std::pow(10.0, e(rng)), std::pow(10.0, e(rng)), std::pow(10.0, e(rng)));
}

// B at a random distance from A, up to 1.2 times the sum of the half
// diagonals, so about half the pairs overlap.
void PlaceNear(const Obb& a, Obb* b, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.2);
  b->center = a.center + RandomUnit(rng) * (u(rng) * (a.half.norm() + b->half.norm()));
}

struct Family {
  const char* name;
  int count;
  std::function<void(std::mt19937_64&, Obb*, Obb*)> make;
};

std::vector<Family> Families() {
  std::vector<Family> f;
  f.push_back({"random", 1000000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
                 std::normal_distribution<double> n;
                 a->center = Eigen::Vector3d(n(rng), n(rng), n(rng));
                 a->axes = RandomRotation(rng);
                 a->half = RandomHalf(rng);
                 b->axes = RandomRotation(rng);
                 b->half = RandomHalf(rng);
                 PlaceNear(*a, b, rng);
               }});
  f.push_back(
      {"parallel axes (signed permutation)", 20000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
         a->center.setZero();
         a->axes = RandomRotation(rng);
         a->half = RandomHalf(rng);
         Eigen::Matrix3d perm = Eigen::Matrix3d::Zero();
         int order[3] = {0, 1, 2};
         std::shuffle(order, order + 3, rng);
         for (int j = 0; j < 3; ++j) perm(order[j], j) = (rng() & 1) ? 1.0 : -1.0;
         if (perm.determinant() < 0) perm.col(0) *= -1.0;
         b->axes = a->axes * perm;
         b->half = RandomHalf(rng);
         PlaceNear(*a, b, rng);
       }});
  f.push_back(
      {"near-parallel (rotation 1e-12..1e-2)", 20000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
         std::uniform_real_distribution<double> e(-12.0, -2.0);
         a->center.setZero();
         a->axes = RandomRotation(rng);
         a->half = RandomHalf(rng);
         b->axes = Eigen::AngleAxisd(std::pow(10.0, e(rng)), RandomUnit(rng)).toRotationMatrix() *
                   a->axes;
         b->half = RandomHalf(rng);
         PlaceNear(*a, b, rng);
       }});
  f.push_back({"touching faces, exact (dyadic, axis-aligned)", 20000,
               [](std::mt19937_64& rng, Obb* a, Obb* b) {
                 // Multiples of 1/64: every sum below is exact, so the boxes
                 // touch exactly (or miss/overlap by exactly 1/64).
                 auto dy = [&](int lo, int hi) {
                   return (lo + static_cast<int>(rng() % (hi - lo + 1))) / 64.0;
                 };
                 a->axes.setIdentity();
                 b->axes.setIdentity();
                 a->half = Eigen::Vector3d(dy(1, 64), dy(1, 64), dy(1, 64));
                 b->half = Eigen::Vector3d(dy(1, 64), dy(1, 64), dy(1, 64));
                 a->center = Eigen::Vector3d(dy(-64, 64), dy(-64, 64), dy(-64, 64));
                 const int axis = static_cast<int>(rng() % 3);
                 const double sign = (rng() & 1) ? 1.0 : -1.0;
                 const double shift = dy(-1, 1);  // -1/64, 0, +1/64
                 b->center = a->center;
                 for (int k = 0; k < 3; ++k) {
                   if (k != axis)
                     b->center[k] += dy(-32, 32) * 0.5;  // faces overlap sideways (or not)
                 }
                 b->center[axis] += sign * (a->half[axis] + b->half[axis] + shift);
               }});
  f.push_back({"touching faces, rotated", 20000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
                 std::uniform_real_distribution<double> u(-1.0, 1.0);
                 const double gaps[] = {0.0, 1e-12, -1e-12, 1e-6, -1e-6, 1e-3, -1e-3};
                 a->axes = RandomRotation(rng);
                 b->axes = a->axes;
                 a->half = RandomHalf(rng);
                 b->half = RandomHalf(rng);
                 a->center = Eigen::Vector3d(u(rng), u(rng), u(rng));
                 const int axis = static_cast<int>(rng() % 3);
                 Eigen::Vector3d local;
                 for (int k = 0; k < 3; ++k) local[k] = u(rng) * (a->half[k] + b->half[k]);
                 local[axis] = a->half[axis] + b->half[axis] + gaps[rng() % 7];
                 b->center = a->center + a->axes * local;
               }});
  f.push_back(
      {"shared edge (B hinged on an edge of A)", 20000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
         std::uniform_real_distribution<double> u(0.0, 1.0);
         const double gaps[] = {0.0, 1e-6, -1e-6, 1e-3, -1e-3};
         const Eigen::Matrix3d frame = RandomRotation(rng);
         a->half = RandomHalf(rng);
         b->half = RandomHalf(rng);
         a->center = Eigen::Vector3d::Zero();
         a->axes = frame;
         // B rotated about x by phi in [0, 90] degrees, its (-y, -z)
         // x-edge on A's (+y, +z) x-edge: they share the edge line.
         const double phi = 0.5 * std::numbers::pi * u(rng);
         const Eigen::Matrix3d R =
             Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
         b->axes = frame * R;
         const Eigen::Vector3d edge_a(u(rng) - 0.5, a->half.y(), a->half.z());
         const Eigen::Vector3d edge_b_local(0.0, -b->half.y(), -b->half.z());
         const Eigen::Vector3d bisector = Eigen::Vector3d(0, 1, 1).normalized();
         b->center = frame * (edge_a - R * edge_b_local + gaps[rng() % 5] * bisector);
       }});
  f.push_back({"identical boxes", 5000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
                 std::normal_distribution<double> n;
                 a->center = Eigen::Vector3d(n(rng), n(rng), n(rng));
                 a->axes = RandomRotation(rng);
                 a->half = RandomHalf(rng);
                 *b = *a;
               }});
  f.push_back({"one inside the other", 20000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
                 std::uniform_real_distribution<double> u(-1.0, 1.0), s(0.01, 0.3);
                 a->center.setZero();
                 a->axes = RandomRotation(rng);
                 a->half = Eigen::Vector3d(1.0, 0.8, 0.6);
                 b->axes = RandomRotation(rng);
                 b->half = a->half.minCoeff() * Eigen::Vector3d(s(rng), s(rng), s(rng));
                 const double room = a->half.minCoeff() - b->half.norm();
                 b->center =
                     a->axes * Eigen::Vector3d(u(rng), u(rng), u(rng)) * (room / std::sqrt(3.0));
                 if (rng() & 1) std::swap(*a, *b);
               }});
  f.push_back({"thin boxes (0 or 1e-9 extents)", 40000, [](std::mt19937_64& rng, Obb* a, Obb* b) {
                 std::normal_distribution<double> n;
                 a->center = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.1;
                 a->axes = RandomRotation(rng);
                 b->axes = (rng() % 4 == 0) ? a->axes : RandomRotation(rng);
                 a->half = RandomHalf(rng);
                 b->half = RandomHalf(rng);
                 const double thin[] = {0.0, 1e-9};
                 for (Obb* box : {a, b}) {
                   const int zeros = static_cast<int>(rng() % 3);  // 0, 1 or 2 thin axes
                   for (int z = 0; z < zeros; ++z) box->half[rng() % 3] = thin[rng() % 2];
                 }
                 PlaceNear(*a, b, rng);
               }});
  return f;
}

TEST(SatVsFclTest, MillionRandomPairsAndDegenerateFamilies) {
  SatVsFcl check;
  Tally total;
  std::printf("%-46s %8s %8s %6s %6s %6s %6s %6s %6s\n", "family", "pairs", "overlap", "c_near",
              "c_bad", "o_near", "o_eps", "o_bad", "f_bad");
  uint64_t seed = 1;
  for (const Family& family : Families()) {
    std::mt19937_64 rng(seed++);
    Tally t;
    Obb a, b;
    for (int s = 0; s < family.count; ++s) {
      family.make(rng, &a, &b);
      check.Check(a, b, &t, family.name);
    }
    std::printf("%-46s %8lld %8lld %6lld %6lld %6lld %6lld %6lld %6lld\n", family.name,
                static_cast<long long>(t.pairs), static_cast<long long>(t.overlapping),
                static_cast<long long>(t.collide_near), static_cast<long long>(t.collide_bad),
                static_cast<long long>(t.obb_near), static_cast<long long>(t.obb_eps),
                static_cast<long long>(t.obb_bad), static_cast<long long>(t.obb_formula_bad));
    // Every family exercises both answers (except the ones that cannot).
    if (std::string(family.name) != "identical boxes" &&
        std::string(family.name) != "one inside the other") {
      EXPECT_GT(t.overlapping, 0) << family.name;
      EXPECT_LT(t.overlapping, t.pairs) << family.name;
    } else {
      EXPECT_EQ(t.overlapping, t.pairs) << family.name;
    }
    total.Add(t);
  }
  std::printf(
      "c_near/o_near: disagreements within %.0e of touching (allowed); o_eps: fcl::OBB's 1e-6\n"
      "epsilon over-reporting a gap fcl::collide confirms; *_bad: anything else (must be 0).\n",
      kTouchBand);
  EXPECT_GE(total.pairs, 1000000);
  EXPECT_EQ(total.collide_bad, 0);
  EXPECT_EQ(total.obb_bad, 0);
  EXPECT_EQ(total.obb_formula_bad, 0);
}

TEST(SatTest, TouchingIsOverlapAndOneUlpApartIsNot) {
  Obb a, b;
  a.half = b.half = Eigen::Vector3d(0.5, 0.5, 0.5);
  b.center = Eigen::Vector3d(1.0, 0.25, -0.25);  // faces touch exactly
  EXPECT_TRUE(ObbOverlap(a, b));
  b.center.x() = 1.0 + 1e-9;
  EXPECT_FALSE(ObbOverlap(a, b));
  // Corner to corner along the diagonal: touching at one point.
  b.center = Eigen::Vector3d(1.0, 1.0, 1.0);
  EXPECT_TRUE(ObbOverlap(a, b));
  b.center = Eigen::Vector3d(1.0, 1.0, 1.0 + 1e-9);
  EXPECT_FALSE(ObbOverlap(a, b));
}

TEST(SatTest, EdgeAxisSeparatesWhatFaceAxesCannot) {
  // Two boxes rotated 45 degrees about different axes, edge to edge: only
  // the cross product of their edges separates them.
  Obb a, b;
  a.axes = Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.axes = Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  a.half = b.half = Eigen::Vector3d(0.5, 0.5, 0.5);
  const double reach =
      std::sqrt(0.5);  // each box's edge is sqrt(0.5) from its centre along the diagonal
  for (double gap : {1e-3, 1e-6}) {
    b.center = (reach + reach + gap) * Eigen::Vector3d(0, 1, 0);
    FclBoxes fcl;
    EXPECT_EQ(ObbOverlap(a, b), fcl.Collide(a, b)) << gap;
    EXPECT_FALSE(ObbOverlap(a, b)) << gap;
  }
  b.center = (2 * reach - 1e-6) * Eigen::Vector3d(0, 1, 0);
  EXPECT_TRUE(ObbOverlap(a, b));
}

TEST(SatTest, NanIsOverlap) {
  Obb a, b;
  a.half = b.half = Eigen::Vector3d(0.1, 0.1, 0.1);
  b.center = Eigen::Vector3d(std::nan(""), 5, 5);
  EXPECT_TRUE(ObbOverlap(a, b));  // conservative
}

TEST(SatTest, CollinearNeedlesOverlap) {
  // Two zero-width boxes on the same line, overlapping: the edge-axis noise
  // must not separate them (the |T| term of our epsilon handles this).
  Obb a, b;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  a.axes = b.axes = R;
  a.half = b.half = Eigen::Vector3d(1.0, 0.0, 0.0);
  a.center = Eigen::Vector3d(0.3, 0.1, -0.2);
  b.center = a.center + R.col(0) * 1.5;
  EXPECT_TRUE(ObbOverlap(a, b));
  b.center = a.center + R.col(0) * 2.5;
  EXPECT_FALSE(ObbOverlap(a, b));
}

}  // namespace
}  // namespace ctab
