// Moving bodies: each body of a robot over a TCP box, as a reference box
// plus bounds on how far the box the model computes can be from it, for
// every reachable TCP of the box. Where cores (core_bodies.h) ask for a box
// inside every configuration's body, which thin lower arms moving by more
// than their thickness do not have, a moving box keeps the body's whole
// extent and bounds its motion instead; two moving boxes are proven to
// overlap everywhere when the exact check's AABB pre-test and every one of
// the 15 inequalities of the separating axis test hold for every box
// within the bounds.
//
// The argument is written in moving_bodies.cc.
#ifndef CTAB_BUILDER_SWEPT_MOVING_BODIES_H_
#define CTAB_BUILDER_SWEPT_MOVING_BODIES_H_

#include <Eigen/Core>
#include <array>

#include "builder/swept/swept_bodies.h"
#include "common/model/delta_robot.h"
#include "common/model/obb.h"

namespace ctab {

// For every reachable TCP p of its box, the box the model computes for the
// body at p (DeltaRobot::Bodies; axes a_k, centre c, half extents h) has
//   |c - center| <= center_dev,
//   |a_k - axes.col(k)| <= axis_dev[k],
//   half_lo[k] <= h_k <= half_hi[k].
// axes' columns are near unit vectors (not necessarily exactly unit).
struct MovingBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  double center_dev = 0;
  Eigen::Vector3d axis_dev = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_hi = Eigen::Vector3d::Zero();
  // Lower bound of the box's reach along W's axis k (its AABB's half
  // width), sum_j |axes(k, j)| h_j; SetReach computes it from the above.
  Eigen::Vector3d reach_lo = Eigen::Vector3d::Zero();
  void SetReach();
};

struct MovingBodySet {
  std::array<MovingBox, kMaxBodies> body;
  std::array<int, kMaxBodies> body_of{};  // body index (DeltaRobot::Bodies order)
  int count = 0;
};

// The moving boxes of `robot` over TCP box `cell`, in W: lower arms first,
// then tools, skipping a body whose motion cannot be bounded (an elbow
// angle interval of pi or more, or a box touching the reach limit).
// REQUIRES: cell.lo <= cell.hi. Bounds hold for reachable TCPs only.
void MovingBodies(const DeltaRobot& robot, const TcpBox& cell, MovingBodySet* out);

// True if for every pair of boxes within the bounds of `a` and `b`
// ObbOverlap (in either order) evaluates every one of its 15 inequalities
// as "not separated": then it says "overlap" for the two bodies at every
// pair of reachable TCPs of the two boxes the moving boxes were made for.
bool OverlapEverywhere(const MovingBox& a, const MovingBox& b);

}  // namespace ctab

#endif  // CTAB_BUILDER_SWEPT_MOVING_BODIES_H_
