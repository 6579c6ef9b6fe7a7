// Core bodies: the argument.
//
// Notation as in docs/cell-model.md Sections 2 and 3 and swept_bodies.cc,
// everything in the base frame B; the finished cores are mapped to W by the
// same rigid X_WB as the bodies, which preserves containment (its rounding,
// O(1e-16) m, is inside the reserves below). C is the TCP box, p any
// REACHABLE TCP in C, mid(C) its centre, h_C its half sizes and
// D = |h_C| its half diagonal, so |p - mid(C)| <= D.
//
// What is claimed, per core K: the box K grown by kCorePad along each of its
// axes lies in the body the model computes at p, for every such p.
//
// (T) Tool k. The body at p is the box {p + c + s : |s_j| <= h_j} with B's
//     axes (the plate translates without turning). K has centre mid(C) + c,
//     B's axes and half extents h_j - Up(h_C,j) - 2 kCorePad (no core if one
//     is <= 0). A point q of K grown by kCorePad has
//     |q_j - (p + c)_j| <= |q_j - mid_j - c_j| + |mid_j - p_j|
//                        <= h_j - Up(h_C,j) - kCorePad + h_C,j < h_j,
//     with kCorePad covering the O(1e-16) m rounding of the centres.
//
// (A) Lower arm i. The body at p is the box with centre (E + P) / 2, axes
//     (u, v, n), u = (P - E) / L, and half extents at least (L/2 + r, r, r)
//     (docs/cell-model.md Section 3). It therefore contains every point
//     within distance r of the segment [E, P]: such a point is
//     X + s with X = c + a u on the segment (|a| <= L/2) and |s| <= r, and
//     its coordinates in (u, v, n) are at most |a| + |s_u|, |s_v|, |s_n|.
//     For the model's computed u, |P - E| / L = |u| differs from 1 by at most
//     frame_slack (swept_bodies.cc step (7); ElbowBounds), which moves the
//     segment's ends along u by L * frame_slack: we keep that much in
//     reserve too.
//   - Elbow. Cut C into 4^3 sub-boxes (as swept step (1)); over each,
//     ElbowAngleBounds gives an interval holding the model's elbow angle.
//     Their union (each shifted by a multiple of 2 pi to lie within pi of the
//     first one's middle; no core if a sub-box gives the whole circle or the
//     union is pi wide or more) is [th_m - hw, th_m + hw]. With
//     E_m = A_i + l1 (cos th_m e_i - sin th_m z), every elbow satisfies
//     |E - E_m| = 2 l1 sin(|th - th_m| / 2) <= l1 hw =: rE (chord <= arc),
//     plus l1 frame_slack for the computed elbow's distance from A_i.
//   - Plate joint. P = p + plate_radius e_i, so with P_m = mid(C) +
//     plate_radius e_i, |P - P_m| <= D =: rP.
//   - For lambda in [0, 1], X_m(lambda) = (1 - lambda) E_m + lambda P_m and
//     the segment's own point X(lambda) = (1 - lambda) E + lambda P satisfy
//     |X(lambda) - X_m(lambda)| <= (1 - lambda) rE + lambda rP =: f(lambda)
//     (triangle inequality; E_m, P_m need not form a configuration).
//   - K has axes u0 = (P_m - E_m) / |P_m - E_m|, v0 = t_i made orthogonal to
//     u0, n0 = u0 x v0, centre X_m of the middle of a range [l0, l1] of
//     lambda, half length (l1 - l0) |P_m - E_m| / 2 along u0 and delta along
//     v0 and n0. Each q in K is X_m(lambda) + s with lambda in [l0, l1] and
//     s orthogonal to u0, |s| <= delta sqrt(2); grown by kCorePad it moves
//     by at most kCorePad sqrt(3). So
//       dist(q, [E, P]) <= |q - X(lambda)| <= delta sqrt(2) + f(lambda) + kCorePad sqrt(3),
//     and q is in the body whenever that is at most r minus the reserves
//     (L + l1) frame_slack and kArmSlack (1e-8 m, for the rounding of all the
//     above, O(1e-15) m). f is linear, so it suffices at l0 and l1.
//   - Choice: the end with the smaller radius (the elbow end lambda = 0 if
//     rE <= rP) gets half of what is left there as delta sqrt(2); the range
//     then extends towards the other end while f stays within the other
//     half. No core if nothing is left at the better end.
//     At the shipped grids (cells of centimetres) the lower arms, 2.4 cm
//     thick, move by more than their radius over a cell, so they have no
//     core; tools (and arms at fine grids) do.
#include "builder/swept/core_bodies.h"

#include "builder/swept/elbow_arc.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ctab {
namespace {

constexpr double kSqrt2 = std::numbers::sqrt2;
constexpr double kSqrt3 = std::numbers::sqrt3;
// Reserve for the rounding of the arm core's own arithmetic (see (A)).
constexpr double kArmSlack = 1e-8;

inline double Up(double y) { return y + (std::abs(y) * 4.5e-16 + 1e-300); }

// The core of tool `tool` over `cell` ((T) above); false if none.
bool ToolCore(const ToolBox& tool, const TcpBox& cell, Obb* out) {
  Eigen::Vector3d half;
  for (int j = 0; j < 3; ++j) {
    const double hc = Up(0.5 * (cell.hi[j] - cell.lo[j]));
    half[j] = tool.half_extents[j] - hc - 2 * kCorePad;
    if (!(half[j] > 0)) return false;
  }
  out->center = 0.5 * (cell.lo + cell.hi) +
                Eigen::Vector3d(tool.center[0], tool.center[1], tool.center[2]);
  out->axes.setIdentity();
  out->half = half;
  return true;
}

// The core of lower arm i over `cell` ((A) above); false if none.
bool ArmCore(const DeltaRobot& robot, int i, const TcpBox& cell, Obb* out) {
  const DeltaGeometry& g = robot.config().geometry;
  ElbowArc arc;
  if (!ElbowArcOver(robot, i, cell, &arc)) return false;
  const double th_m = arc.mid;
  const double hw = arc.half_width;
  const double slack = arc.frame_slack;
  const Eigen::Vector3d& e = robot.e(i);
  const Eigen::Vector3d E_m = robot.Elbow_B(i, th_m);
  const Eigen::Vector3d mid = 0.5 * (cell.lo + cell.hi);
  const Eigen::Vector3d P_m = mid + g.plate_radius * e;
  const double rE = Up(g.upper_arm * hw) + g.upper_arm * slack;
  const double rP = Up(Up((0.5 * (cell.hi - cell.lo)).norm()));
  const double room = g.rod_radius - kArmSlack - kCorePad * kSqrt3 -
                      (g.lower_arm + g.upper_arm) * slack;
  const double best = std::min(rE, rP);
  if (!(room - best > 0)) return false;
  // delta sqrt(2) = half of what is left at the better end; the range
  // reaches towards the other end while f(lambda) <= room - delta sqrt(2).
  const double ds2 = 0.5 * (room - best);
  const double lb = rE <= rP ? 0.0 : 1.0;
  double lo_other = lb;
  if (rE == rP) {
    lo_other = 1.0 - lb;
  } else {
    // f(lambda) = rE + lambda (rP - rE) = room - ds2.
    const double l = (room - ds2 - rE) / (rP - rE);
    lo_other = std::clamp(l, 0.0, 1.0);
  }
  const double l0 = std::min(lb, lo_other), l1 = std::max(lb, lo_other);
  const Eigen::Vector3d along = P_m - E_m;
  const double len = along.norm();
  if (!(len > 0)) return false;
  const Eigen::Vector3d u0 = along / len;
  Eigen::Vector3d v0 = robot.t(i) - robot.t(i).dot(u0) * u0;
  const double vn = v0.norm();
  v0 = vn > 1e-6 ? Eigen::Vector3d(v0 / vn) : u0.unitOrthogonal();
  const Eigen::Vector3d n0 = u0.cross(v0);
  out->center = E_m + (0.5 * (l0 + l1)) * along;
  out->axes.col(0) = u0;
  out->axes.col(1) = v0;
  out->axes.col(2) = n0;
  // The u0 half length is shrunk by a relative 1e-12 so that rounding of the
  // centre cannot take a point past lambda's range by more than that.
  out->half = Eigen::Vector3d(0.5 * (l1 - l0) * len * (1 - 1e-12), ds2 / kSqrt2 * (1 - 1e-12),
                              ds2 / kSqrt2 * (1 - 1e-12));
  return true;
}

}  // namespace

void CoreBodies_B(const DeltaRobot& robot, const TcpBox& cell, BodySet* out_B,
                  std::array<int, kMaxBodies>* body_of) {
  out_B->count = 0;
  for (int i = 0; i < 3; ++i) {
    if (ArmCore(robot, i, cell, &out_B->body[out_B->count])) {
      if (body_of != nullptr) (*body_of)[out_B->count] = i;
      ++out_B->count;
    }
  }
  int k = 3;
  for (const ToolBox& tool : robot.config().tools) {
    if (k >= kMaxBodies) break;
    if (ToolCore(tool, cell, &out_B->body[out_B->count])) {
      if (body_of != nullptr) (*body_of)[out_B->count] = k;
      ++out_B->count;
    }
    ++k;
  }
}

void CoreBodies(const DeltaRobot& robot, const TcpBox& cell, BodySet* out,
                std::array<int, kMaxBodies>* body_of) {
  CoreBodies_B(robot, cell, out, body_of);
  for (int k = 0; k < out->count; ++k) out->body[k] = robot.ToWorld(out->body[k]);
}

}  // namespace ctab
