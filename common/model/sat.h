// The separating axis test for two oriented boxes (Gottschalk, Lin and
// Manocha, "OBBTree", SIGGRAPH 1996): 15 candidate axes, 3 + 3 face normals
// and 9 edge cross products. Boxes are closed: touching is overlap.
#ifndef CTAB_COMMON_MODEL_SAT_H_
#define CTAB_COMMON_MODEL_SAT_H_

#include "common/model/obb.h"

namespace ctab {

// The epsilon of the test; why this value is explained in sat.cc. It only
// ever turns "separated" into "overlap" (conservative), by at most ~1e-12 m
// per metre of box size on face axes.
inline constexpr double kSatEpsilon = 1e-12;

// True if the closed boxes a and b (same frame) share a point (up to
// kSatEpsilon, always erring towards "overlap"). NaN input gives true.
bool ObbOverlap(const Obb& a, const Obb& b) noexcept;

// The same test with explicit epsilons, for cross-checks: r_epsilon is
// added to every |R| entry (Gottschalk; fcl::OBB uses 1e-6), t_epsilon *
// |T|_1 to every right-hand side. ObbOverlap(a, b) ==
// ObbOverlapWithEpsilon(a, b, kSatEpsilon, kSatEpsilon).
bool ObbOverlapWithEpsilon(const Obb& a, const Obb& b, double r_epsilon,
                           double t_epsilon) noexcept;

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_SAT_H_
