// Delta3 reachability (docs/cell-model.md Section 2) with plain doubles, so the config
// loader can validate workspaces without the model (and without Eigen).
//
// For arm i at phi_i = i * 120 degrees, with e_i = (cos phi_i, sin phi_i, 0),
// A_i = base_radius * e_i and P_i = p_B + plate_radius * e_i:
//   d = P_i - A_i, a = d . e_i, b = d . z, rho = hypot(a, b),
//   K = (|d|^2 + upper_arm^2 - lower_arm^2) / (2 upper_arm);
// p_B is reachable iff |K| <= rho for all three arms (no tolerance: a point
// exactly on the boundary is reachable, as the spec says).
//
// Thread-safe, no shared state. REQUIRES: geometry lengths > 0 (validated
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

// A rigorous lower bound on min over the box [lo, hi] (TCPs in B) and over
// the three arms of rho - |K|, by interval arithmetic: a and b are linear in
// p_B and |d|^2 is a sum of squares of one coordinate each, so their
// intervals are exact; only the pairing of rho with K is decoupled, which
// over-estimates by O(box size). The result is lowered by kReachRoundingPad
// to cover floating-point rounding, so bound >= 0 implies DeltaReachable at
// every double point of the box. REQUIRES: lo <= hi per axis.
double DeltaMarginLowerBound(const DeltaGeometry& geometry, const std::array<double, 3>& lo,
                             const std::array<double, 3>& hi);

// Rounding allowance of DeltaMarginLowerBound, metres: its ~20 operations
// on metre-scale values each err by at most ~1 ulp (~2e-16 m per metre),
// so 1e-12 m is a thousandfold margin for cells up to tens of metres.
inline constexpr double kReachRoundingPad = 1e-12;

struct BoxReach {
  enum class Outcome {
    kReachable,    // proved: every point of the box is reachable
    kUnreachable,  // `point` is in the box and not reachable (by arm `arm`)
    kUndecided,    // neither proved nor refuted within the limits; `point` is the closest call
  };
  Outcome outcome = Outcome::kUndecided;
  std::array<double, 3> point{};
  int arm = 0;
  double margin = 0;  // DeltaReachMargin at `point`
};

// Proves or refutes that every point of [lo, hi] is reachable by bisecting
// the box (longest edge first) until DeltaMarginLowerBound certifies each
// piece or the centre of a piece is found unreachable. Pieces with all edges
// below `min_edge` metres, or more than `max_boxes` pieces in all, end the
// search as kUndecided (the box grazes the reach limit). Deterministic.
BoxReach ProveBoxReachable(const DeltaGeometry& geometry, const std::array<double, 3>& lo,
                           const std::array<double, 3>& hi, double min_edge, int max_boxes);

}  // namespace ctab

#endif  // CTAB_BUILDER_CONFIG_REACHABILITY_H_
