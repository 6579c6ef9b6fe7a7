#include "common/model/sat.h"

#include <cmath>

namespace ctab {
namespace {

// Why an epsilon, and why this one.
//
// On the 9 edge axes L = a_i x b_j the test compares |T . L| with the two
// projected radii, all computed from R = A^T B and T = A^T (c_b - c_a). When
// a_i and b_j are (nearly) parallel, L is (nearly) zero and every one of those
// numbers is rounding noise of order u = 1.1e-16 times the magnitudes
// involved, so the noise of |T . L| can exceed the noise of the radii and
// declare "separated" for boxes that overlap deeply. Gottschalk's cure is to
// add a small epsilon to every |R| entry; we do that and also add
// epsilon * |T|_1 to the right-hand side, because the noise of T . L scales
// with |T| while the |R| epsilon scales with the box extents and vanishes for
// needle-like boxes (two zero extents).
//
// Value: kSatEpsilon = 1e-12 (sat.h). It must dominate the rounding of R and T: each entry of R
// and T carries at most ~3u relative error, so the noise on either side of a
// test is below 8u * (|T|_1 + sum of extents) ~ 1e-15 * that sum; 1e-12 is
// ~1000 times more. It must also stay far below the 1e-9 m band inside which
// two boxes count as "touching" for the FCL cross-check: for metre-sized
// boxes it inflates each face test by ~1e-12 m. (Gottschalk and fcl::OBB use
// 1e-6, which over-reports overlap for gaps of up to a few micrometres;
// fcl's own box-box narrowphase uses ~1e-15 for the same reason we give.)
//
// Both terms only ever enlarge the right-hand side, so they can only turn a
// "separated" into an "overlap", never the reverse: the epsilon is
// conservative. A NaN anywhere makes every comparison false, hence "overlap"
// (also conservative).
static_assert(kSatEpsilon == 1e-12, "update the argument above");

}  // namespace

bool ObbOverlap(const Obb& a, const Obb& b) noexcept {
  return ObbOverlapWithEpsilon(a, b, kSatEpsilon, kSatEpsilon);
}

bool ObbOverlapWithEpsilon(const Obb& a, const Obb& b, double r_epsilon,
                           double t_epsilon) noexcept {
  const Eigen::Matrix3d& A = a.axes;
  const Eigen::Matrix3d& B = b.axes;
  const Eigen::Vector3d& ea = a.half;
  const Eigen::Vector3d& eb = b.half;

  // R(i, j) = a_i . b_j; T = the centre offset in a's frame.
  const Eigen::Matrix3d R = A.transpose() * B;
  const Eigen::Vector3d T = A.transpose() * (b.center - a.center);
  const Eigen::Matrix3d AbsR = R.cwiseAbs().array() + r_epsilon;
  const double slack = t_epsilon * T.cwiseAbs().sum();

  // Closed boxes: separated only if the gap is strictly positive.
  // Face normals of a.
  for (int i = 0; i < 3; ++i) {
    const double rb = eb[0] * AbsR(i, 0) + eb[1] * AbsR(i, 1) + eb[2] * AbsR(i, 2);
    if (std::abs(T[i]) > ea[i] + rb + slack) return false;
  }
  // Face normals of b.
  for (int j = 0; j < 3; ++j) {
    const double s = T[0] * R(0, j) + T[1] * R(1, j) + T[2] * R(2, j);
    const double ra = ea[0] * AbsR(0, j) + ea[1] * AbsR(1, j) + ea[2] * AbsR(2, j);
    if (std::abs(s) > ra + eb[j] + slack) return false;
  }
  // Edge cross products a_i x b_j.
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double s = T[i2] * R(i1, j) - T[i1] * R(i2, j);
      const double ra = ea[i1] * AbsR(i2, j) + ea[i2] * AbsR(i1, j);
      const double rb = eb[j1] * AbsR(i, j2) + eb[j2] * AbsR(i, j1);
      if (std::abs(s) > ra + rb + slack) return false;
    }
  }
  return true;
}

}  // namespace ctab
