// Delta3 reachability (spec Section 2) with plain doubles, so the config
// loader can validate workspaces without the model (and without Eigen).
//
// For arm i at phi_i = i * 120 degrees, with e_i = (cos phi_i, sin phi_i, 0),
// A_i = base_radius * e_i and P_i = p_B + plate_radius * e_i:
//   d = P_i - A_i, a = d . e_i, b = d . z, rho = hypot(a, b),
//   K = (|d|^2 + upper_arm^2 - lower_arm^2) / (2 upper_arm);
// p_B is reachable iff |K| <= rho for all three arms (no tolerance: a point
// exactly on the boundary is reachable, as the spec says).
//
// Thread-safe, no allocation. REQUIRES: geometry lengths > 0 (validated
// configs); anything non-finite along the way counts as unreachable.
#ifndef CTAB_BUILDER_CONFIG_REACHABILITY_H_
#define CTAB_BUILDER_CONFIG_REACHABILITY_H_

#include <array>

#include "builder/config/cell_config.h"

namespace ctab {

inline constexpr int kDeltaArms = 3;

struct DeltaReach {
  bool reachable = false;
  // The arm with the smallest margin (0..2): when !reachable, an arm that
  // fails (the first non-finite one, else the one that fails by the most).
  int arm = 0;
  // rho - |K| at that arm, metres: >= 0 reachable, < 0 not; -infinity when
  // some quantity was not finite.
  double margin = 0.0;
  // rho - |K| per arm (NaN where not finite).
  std::array<double, kDeltaArms> arm_margin{};
};

DeltaReach DeltaReachMargin(const DeltaGeometry& geometry, const std::array<double, 3>& p_B);

inline bool DeltaReachable(const DeltaGeometry& geometry, const std::array<double, 3>& p_B) {
  return DeltaReachMargin(geometry, p_B).reachable;
}

}  // namespace ctab

#endif  // CTAB_BUILDER_CONFIG_REACHABILITY_H_
