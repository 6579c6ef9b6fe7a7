// Cell-swept bodies (docs/cell-model.md Section 6): for a box of TCPs, one box per body
// that provably contains that body for every reachable TCP in the box. The
// argument that makes this a proof is written in swept_bodies.cc.
#ifndef CTAB_BUILDER_SWEPT_SWEPT_BODIES_H_
#define CTAB_BUILDER_SWEPT_SWEPT_BODIES_H_

#include <Eigen/Core>

#include "common/model/delta_robot.h"
#include "common/model/obb.h"

namespace ctab {

// A box of TCPs in a robot's base frame: [lo, hi] per axis, lo <= hi.
struct TcpBox {
  Eigen::Vector3d lo;
  Eigen::Vector3d hi;
};

// The TCP box of grid cell (i, j, k) of `robot`'s workspace, grown by
// kCellPad on every side so that it contains every TCP that
// AxisGrid::CellOf maps to this cell despite rounding.
TcpBox GridCellBox(const RobotConfig& robot, const std::array<uint32_t, 3>& grid,
                   const std::array<uint32_t, 3>& cell);

// Rounding guard for cell boxes and swept extents: 1 nm. Every computed
// quantity is O(1 m) and carries a relative rounding error of a few 1e-16,
// so 1e-9 m covers it with a margin of about a million.
inline constexpr double kCellPad = 1e-9;

struct SweptOptions {
  // The cell box is cut into subdivisions^3 sub-boxes; each gets a rigorous
  // bound and the result is their union. More is tighter and slower.
  // Measured (swept_bodies_test VolumeRatioSweptOverExact: mean over lower
  // arms of vol(swept) / vol(exact box at the cell centre); "floor" is the
  // same for the smallest box with the same axes holding the exact boxes at
  // 9^3 points of the cell, which no valid box with those axes can beat):
  //   k              1      2      4      8     floor
  //   two_delta     6.17   5.95   5.87   5.83   5.79
  //   two_delta_fine 3.08  3.02   2.99   2.98   2.97
  // Cost per cell (exact_bench BM_SweptBodiesPerCell, CPU): 1.5, 9, 73,
  // 555 us. k = 4 is within 1.5% of the floor and takes ~2.4 s per robot
  // for a 32^3 grid.
  int subdivisions = 4;
};

// Which code computes the support bounds (swept_bodies.cc step (4)): kAuto
// uses eight sub-boxes per AVX-512 instruction where the CPU has AVX-512F,
// kScalar never does. Both give the same bits; tests set kScalar to
// compare. Process-wide; call it only while no swept bodies are computed.
enum class SweptKernel { kAuto, kScalar };
void SetSweptKernelForTesting(SweptKernel kernel);

// Fills `out` (in W) with body_count() boxes: out->body[k] contains body k
// of `robot` for every reachable TCP in `cell`.
void SweptBodies(const DeltaRobot& robot, const TcpBox& cell, const SweptOptions& options,
                 BodySet* out);

// The same boxes in `robot`'s base frame B, before the mapping to W:
// SweptBodies(...)->body[k] is bit for bit robot.ToWorld(out_B->body[k]).
// They depend only on the robot's geometry and tools (not its mount), so
// robots that differ only in mount can share them (RobotCells::ComputeAll).
void SweptBodies_B(const DeltaRobot& robot, const TcpBox& cell, const SweptOptions& options,
                   BodySet* out_B);

// Axis-aligned boxes in W, (*out)[k] containing body k of `robot` for every
// reachable TCP in `cell`; *count = body_count(). The same argument as
// SweptBodies with the slabs taken along W's axes, so the result is much
// tighter than BoundsOf(SweptBodies(...)). Used for reach envelopes.
void SweptBounds(const DeltaRobot& robot, const TcpBox& cell, const SweptOptions& options,
                 std::array<Aabb, kMaxBodies>* out, int* count);

// The elbow-angle interval of step (2) of swept_bodies.cc for arm i over the
// TCP box `box` (no subdivision): for every reachable p in `box` the elbow
// the model computes (DeltaRobot::Bodies_B) lies on the arc
// A_i + l1 (cos th e_i - sin th z) at an angle th in [lo, hi] modulo 2 pi.
// reachable = false: no TCP of the box is reachable for this arm; full:
// the bound is the whole circle (lo, hi are then unused). frame_slack: the
// bound of step (7) on | |u|^2 - 1 | for the model's computed u (and so on
// the relative error of its elbow's distance from A_i); infinite where the
// box reaches the reachability limit.
struct ElbowBounds {
  bool reachable = false;
  bool full = false;
  double lo = 0, hi = 0;
  double frame_slack = 0;
};
ElbowBounds ElbowAngleBounds(const DeltaRobot& robot, int i, const TcpBox& box);

}  // namespace ctab

#endif  // CTAB_BUILDER_SWEPT_SWEPT_BODIES_H_
