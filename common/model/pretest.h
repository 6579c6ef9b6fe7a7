// The AABB pre-test the exact check runs before the SAT of a body pair
// (docs/cell-model.md Section 4, "Pre-test"): part of the model, so every
// path that tests body pairs (ExactChecker's loops, the SAT lanes of
// sat_lanes.h) computes it with these bits.
#ifndef CTAB_COMMON_MODEL_PRETEST_H_
#define CTAB_COMMON_MODEL_PRETEST_H_

#include <Eigen/Core>

#include "common/model/obb.h"

namespace ctab {

// Boxes whose AABBs are apart by more than this are disjoint, and
// "apart" is the model's answer for them without the SAT (whose epsilon
// credit could still call such boxes overlapping where their best margin
// on its 15 axes is tiny; docs/cell-model.md Section 4). NaN never
// compares greater, so NaN boxes still reach the SAT (which says overlap).
inline constexpr double kAabbApart = 1e-9;

// Half widths of the box's world AABB: sum_j |axes(i, j)| half_j. Eigen's
// product sums rows 0 and 1 as (x0 + x1) + x2 and row 2 as x0 + (x1 + x2)
// (its packet path, then its scalar path); sat_lanes_test holds the lanes
// to these bits.
inline Eigen::Vector3d AabbReach(const Obb& box) { return box.axes.cwiseAbs() * box.half; }

// True if the AABBs of a and b (reaches AabbReach(a), AabbReach(b)) are
// apart by more than kAabbApart on some world axis: the pair is apart
// without the SAT.
inline bool AabbsApart(const Obb& a, const Eigen::Vector3d& reach_a, const Obb& b,
                       const Eigen::Vector3d& reach_b) {
  const Eigen::Vector3d gap = (a.center - b.center).cwiseAbs() - reach_a - reach_b;
  return gap[0] > kAabbApart || gap[1] > kAabbApart || gap[2] > kAabbApart;
}

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_PRETEST_H_
