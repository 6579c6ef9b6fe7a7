#include "common/model/obb.h"

#include <cmath>

namespace ctab {

std::array<Eigen::Vector3d, 8> Obb::Corners() const {
  std::array<Eigen::Vector3d, 8> out;
  for (int k = 0; k < 8; ++k) {
    Eigen::Vector3d p = center;
    for (int j = 0; j < 3; ++j) {
      const double s = (k >> j) & 1 ? half[j] : -half[j];
      p += s * axes.col(j);
    }
    out[k] = p;
  }
  return out;
}

bool Obb::Contains(const Eigen::Vector3d& p, double tolerance) const {
  const Eigen::Vector3d local = axes.transpose() * (p - center);
  for (int j = 0; j < 3; ++j) {
    // Written as !(<=) so that a NaN coordinate is never "contained".
    if (!(std::abs(local[j]) <= half[j] + tolerance)) return false;
  }
  return true;
}

Aabb BoundsOf(const Obb& box) {
  // Half extent along world axis i: sum_j |axes(i, j)| * half_j (the support
  // of the box in direction +-e_i).
  const Eigen::Vector3d reach = box.axes.cwiseAbs() * box.half;
  Aabb out;
  out.lo = box.center - reach;
  out.hi = box.center + reach;
  return out;
}

}  // namespace ctab
