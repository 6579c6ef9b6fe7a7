// When a pair's table may be folded under y -> -y (paper Section IV-E).
//
// The argument. Let M = diag(1, -1, 1), the reflection y -> -y of a base
// frame. A folded pair answers the cell (i_a, j_a, k_a, i_b, j_b, k_b) with
// j_a >= n_y / 2 at (i_a, n_y-1-j_a, k_a, i_b, n_y-1-j_b, k_b). That is sound
// iff for all TCPs p_a, p_b in the workspaces:
//   collide(p_a, p_b) <=> collide(M p_a, M p_b)                        (1)
// and the cell of M p is the mirrored cell of p on the y axis            (2)
//
// (a) One robot under M. Arms sit at phi_i = 0, 120, 240 degrees. M e_0 = e_0
//     and M e_1 = e_2, M e_2 = e_1 (cos is even, sin odd, 240 = -120). For
//     arm 2 at TCP M p: d_2 = M p + r e_2 - R e_2 = M d_1, so a = d.e and
//     b = d.z are those of arm 1 at p (M is orthogonal and fixes z), hence
//     th_2(M p) = th_1(p), E_2(M p) = M E_1(p), P_2(M p) = M P_1(p); arm 0
//     maps to itself the same way. In the lower-arm box, M t_1 = -t_2 (and
//     M t_0 = -t_0): u_2 = M u_1, tu_2 = -tu_1, v_2 = -M v_1, n_2 = M n_1
//     (M flips the cross product's handedness). Half extents use |tu| and
//     1 - tu^2, so they are equal, and a box { c + sum s_k a_k, |s_k| <= h_k }
//     does not change when an axis changes sign: box_2(M p) = M box_1(p) as a
//     set. Reachability
//     (|K| <= rho per arm) is permuted the same way. Tools are axis-aligned
//     boxes at p + c_k: under M they become boxes at M p + M c_k, so the tool
//     set maps onto itself iff every tool (c, h) has a partner (M c, h).
//     Geometry scalars (radii, lengths) are untouched: any geometry works.
// (b) Both robots under one world reflection. In W robot r's reflection is
//     x -> P_r + R(yaw_r) M R(yaw_r)^T (x - P_r): the reflection across the
//     vertical plane through P_r containing its base x axis. Overlap of
//     bodies is invariant under any isometry applied to both robots, so (1)
//     holds if the two planes coincide: yaw_a = yaw_b (mod 180 degrees) and
//     P_b - P_a (horizontal part) parallel to that x axis. z offsets are free.
// (c) Cells. With min_y = -max_y the cell j interval [lower(j), upper(j)]
//     reflects onto [lower(n-1-j), upper(n-1-j)] (up to rounding, which the
//     kCellPad padding of every cell box covers), giving (2); n_y is a power
//     of two >= 2, so it is even and the halves are equal. Both robots'
//     workspaces must satisfy it (the grid count is shared).
// Then for a query (p_a, p_b) in the folded half that collides, (M p_a, M p_b)
// collides by (1) and lies in the stored mirrored cell by (2); that cell's
// swept bodies contain the bodies at M p, so it is marked. The swept boxes
// themselves need not be mirror images of each other.
// Floating point: mount yaws and positions come from decimal text, so the
// plane test uses kPlaneTolerance; a violation that small moves any body
// point by <= 3 m * 1e-12 (reach of our cells: < 3 m) = 3e-12 m, three orders
// below the 1e-9 m kCellPad that every cell box already carries for
// rounding. Workspace bounds and tool boxes are compared exactly, because
// a decimal literal and its negation parse to exactly negated doubles.
#include "builder/encode/symmetry.h"

#include <cmath>
#include <numbers>
#include <sstream>

namespace ctab {
namespace {

// See the floating-point paragraph above.
constexpr double kPlaneTolerance = 1e-12;

bool ToolsSymmetric(const RobotConfig& r, std::string* why) {
  std::vector<bool> used(r.tools.size(), false);
  for (size_t k = 0; k < r.tools.size(); ++k) {
    const ToolBox& t = r.tools[k];
    bool found = false;
    for (size_t q = 0; q < r.tools.size() && !found; ++q) {
      const ToolBox& m = r.tools[q];
      if (used[q]) continue;
      if (m.center[0] == t.center[0] && m.center[1] == -t.center[1] && m.center[2] == t.center[2] &&
          m.half_extents == t.half_extents) {
        used[q] = true;
        found = true;
      }
    }
    if (!found) {
      std::ostringstream s;
      s << "robot " << r.name << ": tool " << k << " has no mirror image under y -> -y";
      *why = s.str();
      return false;
    }
  }
  return true;
}

// Angle difference reduced to [-pi/2, pi/2): zero iff the two directions are
// parallel or antiparallel.
double AxisAngleGap(double a, double b) {
  double d = std::remainder(a - b, std::numbers::pi);
  return d;
}

}  // namespace

FoldDecision DecideFold(const CellConfig& config, int robot_a, int robot_b) {
  FoldDecision d;
  const RobotConfig& a = config.robots[robot_a];
  const RobotConfig& b = config.robots[robot_b];
  for (const RobotConfig* r : {&a, &b}) {
    if (r->kind != "delta3") {
      d.reason = "robot " + r->name + ": kind " + r->kind + " has no known mirror symmetry";
      return d;
    }
    if (r->workspace.min[1] != -r->workspace.max[1]) {
      std::ostringstream s;
      s << "robot " << r->name << ": workspace y [" << r->workspace.min[1] << ", "
        << r->workspace.max[1] << "] is not symmetric about y = 0, so y -> -y does not map "
        << "grid cells onto grid cells";
      d.reason = s.str();
      return d;
    }
    if (!ToolsSymmetric(*r, &d.reason)) return d;
  }
  if (config.grid[1] < 2 || config.grid[1] % 2 != 0) {
    d.reason = "grid y count is not even";
    return d;
  }
  if (std::abs(AxisAngleGap(a.mount.yaw, b.mount.yaw)) > kPlaneTolerance) {
    std::ostringstream s;
    s << "base x axes of " << a.name << " and " << b.name << " are not parallel (yaw differs by "
      << (a.mount.yaw - b.mount.yaw) * 180.0 / std::numbers::pi << " deg, not a multiple of 180)";
    d.reason = s.str();
    return d;
  }
  // Lateral offset of b's mount from the vertical plane through a's mount
  // and a's base x axis (direction (cos yaw, sin yaw) in W).
  const double dx = b.mount.position[0] - a.mount.position[0];
  const double dy = b.mount.position[1] - a.mount.position[1];
  const double lateral = -std::sin(a.mount.yaw) * dx + std::cos(a.mount.yaw) * dy;
  if (std::abs(lateral) > kPlaneTolerance) {
    std::ostringstream s;
    s << "mount of " << b.name << " is " << lateral << " m off the mirror plane of " << a.name
      << " (the vertical plane containing its base x axis)";
    d.reason = s.str();
    return d;
  }
  d.fold = true;
  d.reason =
      "both mounts lie in one vertical plane containing both base x axes, workspaces "
      "and tools are symmetric in y";
  return d;
}

}  // namespace ctab
