// Moving bodies: the argument.
//
// Notation as in docs/cell-model.md Sections 2 to 4 and core_bodies.cc:
// C is the TCP box, p any REACHABLE TCP in C, mid(C) its centre, h_C its
// half sizes, D = |h_C|, so |p - mid(C)| <= D. Everything below is first in
// the base frame B; the mount X_WB is a rotation about z plus a shift,
// applied to the reference box by the same matrix the model applies to its
// bodies, so every distance bound carries over to W unchanged (their
// rounding, O(1e-16) m, is covered by step 3 below).
//
// 1. Bounds per body. For a body computed at p we bound its centre, its
//    three axis vectors AS COMPUTED (not the ideal unit vectors), and its
//    half extents from below.
//
//    (T) Tool k: centre p + c_k, axes those of B, half extents fixed. So
//        centre = mid(C) + c_k, center_dev = D, axis_dev = 0, half_lo = h_k.
//
//    (A) Lower arm i (DeltaRobot::Bodies_B): E the computed elbow, P = p +
//        plate_radius e_i, u = (P - E) / L, tu = t_i . u, w = t_i - tu u,
//        v = w / |w| (|w| > 1e-12 is guaranteed below), n = u x v, centre
//        (E + P) / 2, half extents (L/2 + (w/2)|tu| + r,
//        (w/2) sqrt(1 - tu^2) + r, r).
//      - Elbow: ElbowArcOver gives th_m and hw with every elbow angle within
//        hw of th_m, and the computed elbow within l1 frame_slack of the
//        ideal one on its arc (swept_bodies.h). With E_m the elbow at th_m,
//        |E - E_m| <= l1 hw + l1 frame_slack =: rE (chord <= arc).
//      - Plate joint: with P_m = mid(C) + plate_radius e_i, |P - P_m| <= D =: rP.
//      - Centre: c0 = (E_m + P_m) / 2, |centre - c0| <= (rE + rP) / 2.
//      - u: u0 = (P_m - E_m) / L, |u - u0| <= (rE + rP) / L =: du.
//      - tu: tu0 = t_i . u0, |tu - tu0| <= du (|t_i| = 1).
//      - w: w0 = t_i - tu0 u0; w - w0 = -(tu - tu0) u - tu0 (u - u0), so
//        |w - w0| <= du (|u0| + du) + |tu0| du =: dw. We require
//        |w0| - dw > 1e-6, so the model's |w| > 1e-12 branch is taken.
//      - v: v0 = w0 / |w0|. For any w, w0 != 0,
//        |w/|w| - w0/|w0|| <= |w - w0| / |w0| + | |w0| - |w| | / |w0|
//                          <= 2 |w - w0| / |w0|, so |v - v0| <= 2 dw / |w0| =: dv.
//      - n: n0 = u0 x v0; n - n0 = (u - u0) x v + u0 x (v - v0), so
//        |n - n0| <= du |v| + |u0| dv with |v| <= 1 + 1e-15.
//      - Half extents: |tu| >= max(0, |tu0| - du) =: tl and
//        |tu| <= min(1, |tu0| + du) =: th, so h_u >= L/2 + (w/2) tl + r and
//        h_v >= (w/2) sqrt(max(0, 1 - th^2)) + r, h_n = r.
//      No bound if rE, D or the frame slack is not finite or the arc is
//      pi wide or more (ElbowArcOver fails).
//
// 2. The proof (OverlapEverywhere). ObbOverlap(x, y) computes, with x's
//    axes a_i, y's axes b_j, R_ij = a_i . b_j and T_i = a_i . (c_y - c_x),
//    and says "overlap" iff none of these 15 tests finds a gap:
//      face x_i:  |T_i|                      <= hx_i + sum_j hy_j |R_ij|
//      face y_j:  |sum_i T_i R_ij|           <= sum_i hx_i |R_ij| + hy_j
//      edge i,j:  |T_i2 R_i1j - T_i1 R_i2j|  <= hx_i1 |R_i2j| + hx_i2 |R_i1j|
//                                               + hy_j1 |R_ij2| + hy_j2 |R_ij1|
//    (i1, i2 = i + 1, i + 2 mod 3, the same for j), each right-hand side
//    grown by its epsilon terms: eps = kSatEpsilon times the half extents
//    that multiply an |R| entry, plus eps |T|_1 (sat.cc).
//    With a_i = a0_i + alpha, |alpha| <= da_i, b_j = b0_j + beta,
//    |beta| <= db_j, and c_y - c_x = d0 + gamma, |gamma| <= dc = dev_x + dev_y:
//      R_ij - R0_ij = a0_i . beta + alpha . b0_j + alpha . beta, so
//        |R_ij - R0_ij| <= |a0_i| db_j + da_i |b0_j| + da_i db_j =: eR_ij;
//      T_i - T0_i = a0_i . gamma + alpha . d0 + alpha . gamma, so
//        |T_i - T0_i| <= |a0_i| dc + da_i |d0| + da_i dc =: eT_i;
//      and a product xy with |x - x0| <= ex, |y - y0| <= ey differs from
//      x0 y0 by at most ex |y0| + |x0| ey + ex ey.
//    So in exact arithmetic every left-hand side is at most its reference
//    value plus such error terms (LHS_hi), and every right-hand side at
//    least its value with the half extents at half_lo and each |R_ij| at
//    max(0, |R0_ij| - eR_ij) (RHS_lo), its epsilon terms at least C (the
//    same with |T|_1 at max(0, |T0|_1 - sum eT)).
//    Before the SAT the exact check skips box pairs whose world AABBs are
//    apart (exact_check.cc). Along W's axis k the offset of the centres is
//    at most |d0_k| + dc and each box reaches sum_j |axes(k, j)| h_j, at
//    least sum_j max(0, |a0(k, j)| - da_j) half_lo_j (|a_j(k) - a0_j(k)| <=
//    da_j), so the AABBs overlap at every configuration if the offset bound
//    plus 2N is at most the two reach bounds.
//    Floating point: sat.cc bounds the rounding of either side of a test by
//    8u (|T|_1 + the six half extents), u = 2^-53; N = 1e-14 (|T|_1 upper
//    bound + the half_hi sum) is about ten times that, and also covers the
//    rounding of this function's own arithmetic (O(u) relative on the same
//    magnitudes). A face test passes in the model if LHS_hi + 2N <= RHS_lo:
//    the boxes then truly overlap along every face axis. An edge test
//    passes if LHS_hi + 2N <= RHS_lo + C.
//    The bounds are symmetric in the two boxes (face x_i in y's frame is
//    face y_j in x's, edge axes change sign), so the proof holds for
//    either argument order.
//    Why C on edge axes only: where an edge axis a_i x b_j vanishes (tools
//    of two robots with the same yaw have parallel axes), both sides are 0
//    in exact arithmetic and the model passes the test through its
//    epsilon; C is that epsilon, and it exceeds 2N wherever the halves it
//    multiplies are not tiny against |T|_1.
//
// 3. Mount. The reference box is mapped to W by X_WB like the model's
//    bodies; the two products' roundings differ by below 1e-12 m for
//    positions within 1 km (centre_dev grows by that) and the axes' by
//    1e-15 (axis_dev grows by that).
#include "builder/swept/moving_bodies.h"

#include <algorithm>
#include <cmath>

#include "builder/swept/elbow_arc.h"
#include "common/model/sat.h"

namespace ctab {
namespace {

// A relative rounding allowance for the deviation bounds (a few ulps).
inline double Up(double y) { return y + (std::abs(y) * 1e-15 + 1e-300); }

void ToolBody(const ToolBox& tool, const TcpBox& cell, double D, MovingBox* out) {
  out->center = 0.5 * (cell.lo + cell.hi) +
                Eigen::Vector3d(tool.center[0], tool.center[1], tool.center[2]);
  out->axes.setIdentity();
  out->center_dev = D;
  out->axis_dev.setZero();
  out->half_lo = Eigen::Vector3d(tool.half_extents[0], tool.half_extents[1], tool.half_extents[2]);
  out->half_hi = out->half_lo;
}

bool ArmBody(const DeltaRobot& robot, int i, const TcpBox& cell, double D, MovingBox* out) {
  const DeltaGeometry& g = robot.config().geometry;
  ElbowArc arc;
  if (!ElbowArcOver(robot, i, cell, &arc)) return false;
  const double L = g.lower_arm, l1 = g.upper_arm;
  const double rE = Up(l1 * arc.half_width + l1 * arc.frame_slack);
  const double rP = D;
  if (!std::isfinite(rE) || !std::isfinite(rP)) return false;
  const Eigen::Vector3d E_m = robot.Elbow_B(i, arc.mid);
  const Eigen::Vector3d P_m = 0.5 * (cell.lo + cell.hi) + g.plate_radius * robot.e(i);
  const Eigen::Vector3d u0 = (P_m - E_m) / L;
  const double du = Up((rE + rP) / L);
  const double u0n = u0.norm();
  const double tu0 = robot.t(i).dot(u0);
  const Eigen::Vector3d w0 = robot.t(i) - tu0 * u0;
  const double dw = Up(du * (u0n + du) + std::abs(tu0) * du);
  const double w0n = w0.norm();
  if (!(w0n - dw > 1e-6)) return false;
  const Eigen::Vector3d v0 = w0 / w0n;
  const double dv = Up(2 * dw / w0n);
  const Eigen::Vector3d n0 = u0.cross(v0);
  const double dn = Up(du * (1 + 1e-15) + u0n * dv);
  out->center = 0.5 * (E_m + P_m);
  out->center_dev = Up(0.5 * (rE + rP));
  out->axes.col(0) = u0;
  out->axes.col(1) = v0;
  out->axes.col(2) = n0;
  out->axis_dev = Eigen::Vector3d(du, dv, dn);
  const double tl = std::max(0.0, std::abs(tu0) - du);
  const double th = std::min(1.0, std::abs(tu0) + du);
  out->half_lo = Eigen::Vector3d(0.5 * L + 0.5 * g.lower_arm_width * tl + g.rod_radius,
                                 0.5 * g.lower_arm_width * std::sqrt(std::max(0.0, 1.0 - th * th)) +
                                     g.rod_radius,
                                 g.rod_radius);
  out->half_hi = Eigen::Vector3d(0.5 * L + 0.5 * g.lower_arm_width * th + g.rod_radius,
                                 0.5 * g.lower_arm_width * std::sqrt(std::max(0.0, 1.0 - tl * tl)) +
                                     g.rod_radius,
                                 g.rod_radius);
  return true;
}

// Upper bound of |x y| and of x y's distance from x0 y0, as in 2. above.
inline double ProductDev(double x0, double ex, double y0, double ey) {
  return ex * std::abs(y0) + std::abs(x0) * ey + ex * ey;
}

}  // namespace

void MovingBox::SetReach() {
  for (int k = 0; k < 3; ++k) {
    reach_lo[k] = 0;
    for (int j = 0; j < 3; ++j) {
      reach_lo[k] += std::max(0.0, std::abs(axes(k, j)) - axis_dev[j]) * half_lo[j];
    }
  }
}

void MovingBodies(const DeltaRobot& robot, const TcpBox& cell, MovingBodySet* out) {
  out->count = 0;
  const double D = Up(Up((0.5 * (cell.hi - cell.lo)).norm()));
  MovingBox box;
  for (int i = 0; i < 3; ++i) {
    if (ArmBody(robot, i, cell, D, &box)) {
      out->body_of[out->count] = i;
      out->body[out->count++] = box;
    }
  }
  int k = 3;
  for (const ToolBox& tool : robot.config().tools) {
    if (k >= kMaxBodies) break;
    ToolBody(tool, cell, D, &box);
    out->body_of[out->count] = k++;
    out->body[out->count++] = box;
  }
  const Eigen::Matrix3d& rot = robot.X_WB().linear();
  for (int j = 0; j < out->count; ++j) {
    MovingBox& b = out->body[j];
    b.center = robot.X_WB() * b.center;
    b.axes = rot * b.axes;
    b.center_dev += 1e-12;
    b.axis_dev.array() += 1e-15;
    b.SetReach();
  }
}

bool OverlapEverywhere(const MovingBox& x, const MovingBox& y) {
  constexpr double kEps = kSatEpsilon;
  const Eigen::Vector3d d0 = y.center - x.center;
  const double dc = x.center_dev + y.center_dev;
  // The world AABBs overlap (the exact check's pre-test, see 2. above),
  // first because it is the cheapest test: the centre offset along W's
  // axis k against the boxes' reach bounds along it. 2N is bounded here
  // with |T|_1 <= 3 (1 + 2 max da) (|d0| + dc), since each |a0_i| is at
  // most 1 + da_i (u0 is the only axis not made unit, off by at most du).
  const double da_max = x.axis_dev.maxCoeff();
  const double two_n_aabb =
      2e-14 * (3 * (1 + 2 * da_max) * (d0.norm() + dc) + x.half_hi.sum() + y.half_hi.sum());
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(d0[k]) + dc + two_n_aabb <= x.reach_lo[k] + y.reach_lo[k])) return false;
  }
  const Eigen::Matrix3d R0 = x.axes.transpose() * y.axes;
  const Eigen::Vector3d T0 = x.axes.transpose() * d0;
  const double d0n = d0.norm();
  double na[3], nb[3], eT[3];
  for (int i = 0; i < 3; ++i) {
    na[i] = x.axes.col(i).norm();
    nb[i] = y.axes.col(i).norm();
  }
  double t1_hi = 0, t1_lo = 0;
  for (int i = 0; i < 3; ++i) {
    eT[i] = na[i] * dc + x.axis_dev[i] * d0n + x.axis_dev[i] * dc;
    t1_hi += std::abs(T0[i]) + eT[i];
    t1_lo += std::abs(T0[i]) - eT[i];
  }
  t1_lo = std::max(0.0, t1_lo);
  double eR[3][3], Rlo[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      eR[i][j] = na[i] * y.axis_dev[j] + x.axis_dev[i] * nb[j] + x.axis_dev[i] * y.axis_dev[j];
      Rlo[i][j] = std::max(0.0, std::abs(R0(i, j)) - eR[i][j]);
    }
  }
  const Eigen::Vector3d& hx = x.half_lo;
  const Eigen::Vector3d& hy = y.half_lo;
  const double two_n = 2e-14 * (t1_hi + x.half_hi.sum() + y.half_hi.sum());
  const double t_credit = kEps * t1_lo;
  // Face normals of x.
  for (int i = 0; i < 3; ++i) {
    const double lhs = std::abs(T0[i]) + eT[i];
    const double rhs = hx[i] + hy[0] * Rlo[i][0] + hy[1] * Rlo[i][1] + hy[2] * Rlo[i][2];
    if (!(lhs + two_n <= rhs)) return false;
  }
  // Face normals of y.
  for (int j = 0; j < 3; ++j) {
    double s0 = 0, dev = 0, rhs = hy[j];
    for (int i = 0; i < 3; ++i) {
      s0 += T0[i] * R0(i, j);
      dev += ProductDev(T0[i], eT[i], R0(i, j), eR[i][j]);
      rhs += hx[i] * Rlo[i][j];
    }
    if (!(std::abs(s0) + dev + two_n <= rhs)) return false;
  }
  // Edge cross products x_i x y_j.
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double s0 = T0[i2] * R0(i1, j) - T0[i1] * R0(i2, j);
      const double dev = ProductDev(T0[i2], eT[i2], R0(i1, j), eR[i1][j]) +
                         ProductDev(T0[i1], eT[i1], R0(i2, j), eR[i2][j]);
      const double rhs = hx[i1] * Rlo[i2][j] + hx[i2] * Rlo[i1][j] + hy[j1] * Rlo[i][j2] +
                         hy[j2] * Rlo[i][j1];
      const double credit = kEps * (hx[i1] + hx[i2] + hy[j1] + hy[j2]) + t_credit;
      if (!(std::abs(s0) + dev + two_n <= rhs + credit)) return false;
    }
  }
  return true;
}

}  // namespace ctab
