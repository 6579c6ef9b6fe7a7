#include "builder/config/reachability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ctab {

namespace {

// e_i = (cos phi_i, sin phi_i, 0) with phi_i = i * 120 degrees, evaluated as
// the spec writes it (std::cos(i * 2 pi / 3)), once: the workspace check
// calls DeltaReachMargin for every grid corner.
struct ArmDirections {
  std::array<double, kDeltaArms> cos_phi, sin_phi;
};

const ArmDirections& Directions() {
  static const ArmDirections dirs = [] {
    constexpr double kArmStep = 2.0 * 3.14159265358979323846 / 3.0;
    ArmDirections d;
    for (int i = 0; i < kDeltaArms; ++i) {
      d.cos_phi[i] = std::cos(i * kArmStep);
      d.sin_phi[i] = std::sin(i * kArmStep);
    }
    return d;
  }();
  return dirs;
}

}  // namespace

DeltaReach DeltaReachMargin(const DeltaGeometry& g, const std::array<double, 3>& p_B) {
  const ArmDirections& dirs = Directions();
  DeltaReach out;
  out.reachable = true;
  out.margin = std::numeric_limits<double>::infinity();
  int first_nonfinite = -1;
  for (int i = 0; i < kDeltaArms; ++i) {
    const double c = dirs.cos_phi[i];
    const double s = dirs.sin_phi[i];
    // d = P_i - A_i = p_B + (plate_radius - base_radius) * e_i.
    const double r = g.plate_radius - g.base_radius;
    const double dx = p_B[0] + r * c;
    const double dy = p_B[1] + r * s;
    const double dz = p_B[2];
    const double a = dx * c + dy * s;
    const double b = dz;
    const double rho = std::hypot(a, b);
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double k =
        (d2 + g.upper_arm * g.upper_arm - g.lower_arm * g.lower_arm) / (2.0 * g.upper_arm);
    const double m = rho - std::fabs(k);
    if (!std::isfinite(rho) || !std::isfinite(k) || !std::isfinite(m)) {
      out.arm_margin[i] = std::numeric_limits<double>::quiet_NaN();
      if (first_nonfinite < 0) first_nonfinite = i;
      continue;
    }
    out.arm_margin[i] = m;
    if (m < out.margin) {
      out.margin = m;
      out.arm = i;
    }
  }
  if (first_nonfinite >= 0) {
    out.reachable = false;
    out.arm = first_nonfinite;
    out.margin = -std::numeric_limits<double>::infinity();
    return out;
  }
  // Same comparison as the spec: |K| <= rho.
  out.reachable = !(out.margin < 0.0);
  return out;
}

namespace {

struct Interval {
  double lo, hi;
};

Interval Add(Interval a, Interval b) { return {a.lo + b.lo, a.hi + b.hi}; }
Interval Scale(Interval a, double k) {
  return k >= 0 ? Interval{a.lo * k, a.hi * k} : Interval{a.hi * k, a.lo * k};
}
Interval Shift(Interval a, double k) { return {a.lo + k, a.hi + k}; }
Interval Abs(Interval a) {
  if (a.lo >= 0) return a;
  if (a.hi <= 0) return {-a.hi, -a.lo};
  return {0.0, std::max(-a.lo, a.hi)};
}
Interval Square(Interval a) {
  Interval m = Abs(a);
  return {m.lo * m.lo, m.hi * m.hi};
}

}  // namespace

double DeltaMarginLowerBound(const DeltaGeometry& g, const std::array<double, 3>& lo,
                             const std::array<double, 3>& hi) {
  const ArmDirections& dirs = Directions();
  const Interval x{lo[0], hi[0]}, y{lo[1], hi[1]}, z{lo[2], hi[2]};
  const double r = g.plate_radius - g.base_radius;
  double bound = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kDeltaArms; ++i) {
    const double c = dirs.cos_phi[i];
    const double s = dirs.sin_phi[i];
    // Same quantities as DeltaReachMargin, as intervals over the box.
    const Interval dx = Shift(x, r * c), dy = Shift(y, r * s), dz = z;
    const Interval a = Shift(Add(Scale(x, c), Scale(y, s)), r);  // d . e_i, e_i unit
    const Interval abs_a = Abs(a), abs_b = Abs(dz);
    const double rho_lo = std::hypot(abs_a.lo, abs_b.lo);  // hypot grows with |a| and |b|
    const Interval d2 = Add(Add(Square(dx), Square(dy)), Square(dz));
    const double u2_minus_l2 = g.upper_arm * g.upper_arm - g.lower_arm * g.lower_arm;
    const Interval k = Scale(Shift(d2, u2_minus_l2), 1.0 / (2.0 * g.upper_arm));
    const double k_abs_hi = std::max(std::fabs(k.lo), std::fabs(k.hi));
    const double m = rho_lo - k_abs_hi;
    if (!std::isfinite(m)) return -std::numeric_limits<double>::infinity();
    bound = std::min(bound, m);
  }
  return bound - kReachRoundingPad;
}

BoxReach ProveBoxReachable(const DeltaGeometry& g, const std::array<double, 3>& lo,
                           const std::array<double, 3>& hi, double min_edge, int max_boxes) {
  struct Box {
    std::array<double, 3> lo, hi;
  };
  BoxReach out;
  out.margin = std::numeric_limits<double>::infinity();
  std::vector<Box> stack{{lo, hi}};
  int boxes = 0;
  bool undecided = false;
  while (!stack.empty()) {
    Box b = stack.back();
    stack.pop_back();
    if (DeltaMarginLowerBound(g, b.lo, b.hi) >= 0.0) continue;
    std::array<double, 3> mid;
    for (int k = 0; k < 3; ++k) mid[k] = b.lo[k] + (b.hi[k] - b.lo[k]) / 2;
    DeltaReach r = DeltaReachMargin(g, mid);
    if (!r.reachable) {
      out.outcome = BoxReach::Outcome::kUnreachable;
      out.point = mid;
      out.arm = r.arm;
      out.margin = r.margin;
      return out;
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (b.hi[k] - b.lo[k] > b.hi[axis] - b.lo[axis]) axis = k;
    if (b.hi[axis] - b.lo[axis] <= min_edge || ++boxes > max_boxes) {
      // Keep searching the rest for a real counterexample, remember the closest call.
      undecided = true;
      if (r.margin < out.margin) {
        out.point = mid;
        out.arm = r.arm;
        out.margin = r.margin;
      }
      if (boxes > max_boxes) break;
      continue;
    }
    Box first = b, second = b;
    first.hi[axis] = mid[axis];
    second.lo[axis] = mid[axis];
    stack.push_back(second);
    stack.push_back(first);  // low half first: deterministic, depth-first
  }
  out.outcome = undecided ? BoxReach::Outcome::kUndecided : BoxReach::Outcome::kReachable;
  return out;
}

}  // namespace ctab
