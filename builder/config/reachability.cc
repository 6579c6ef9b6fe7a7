#include "builder/config/reachability.h"

#include <cmath>
#include <limits>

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

}  // namespace ctab
