// Oriented bounding boxes and axis-aligned bounds, in a frame the caller
// names (the model keeps every body in the world frame W).
#ifndef CTAB_COMMON_MODEL_OBB_H_
#define CTAB_COMMON_MODEL_OBB_H_

#include <Eigen/Core>
#include <array>

namespace ctab {

// A closed box: { center + axes * s : |s_k| <= half_k }.
// axes' columns are orthonormal and right-handed; half >= 0.
struct Obb {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();

  double Volume() const { return 8.0 * half.x() * half.y() * half.z(); }
  // The 8 corners, corner k takes sign bit j of k for axis j.
  std::array<Eigen::Vector3d, 8> Corners() const;
  // True if p lies in the box grown by `tolerance` along every axis.
  bool Contains(const Eigen::Vector3d& p, double tolerance = 0.0) const;
};

struct Aabb {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e300);

  bool Empty() const { return (lo.array() > hi.array()).any(); }
  void Extend(const Aabb& o) {
    lo = lo.cwiseMin(o.lo);
    hi = hi.cwiseMax(o.hi);
  }
  // Closed boxes: touching counts as overlap.
  bool Overlaps(const Aabb& o) const {
    return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
  }
};

Aabb BoundsOf(const Obb& box);

// Upper bound on the number of bodies per robot: 3 lower arms + tools.
inline constexpr int kMaxTools = 8;
inline constexpr int kMaxBodies = 3 + kMaxTools;

// A robot's bodies at one configuration (or swept over one cell), in W.
// Fixed capacity so the exact check and the builder allocate nothing.
struct BodySet {
  std::array<Obb, kMaxBodies> body;
  int count = 0;
};

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_OBB_H_
