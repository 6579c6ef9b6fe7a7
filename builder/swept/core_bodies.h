// Core bodies: the inner counterpart of cell-swept bodies (swept_bodies.h).
// For a box C of TCPs, a core of body k is a box that body k contains, as
// the model computes it (DeltaRobot::Bodies), for EVERY reachable TCP in C,
// with room to spare: the core grown by kCorePad along every axis is still
// inside. A body may have no core (the body moves too much over C); the
// argument that makes these inner bounds is written in core_bodies.cc.
//
// Use: a 6D cell of a pair is proven colliding when some core of robot a's
// cell and some core of robot b's cell overlap by the ordinary box test
// (ObbOverlap): its epsilon errs towards "overlap" by far less than the
// 2 * kCorePad the cores hold in reserve, so the bodies really overlap at
// every configuration of the cell, and the exact check reports it.
#ifndef CTAB_BUILDER_SWEPT_CORE_BODIES_H_
#define CTAB_BUILDER_SWEPT_CORE_BODIES_H_

#include "builder/swept/swept_bodies.h"
#include "common/model/delta_robot.h"
#include "common/model/obb.h"

namespace ctab {

// Reserve of every core, metres: the core grown by kCorePad on every axis
// lies in the body at every TCP of its box. 2 nm: three orders above the
// SAT's tolerance towards overlap (1e-12 m per metre of box size, so below
// 1e-11 m for boxes within a few metres of each other), and six above the
// rounding of the core's and the body's own arithmetic and of the mount
// transform (O(1e-15) m).
inline constexpr double kCorePad = 2e-9;

// The cores of `robot` over TCP box `cell`, in W: out->body[0 .. count)
// are the cores of the bodies that have one (lower arms first, then tools,
// in body order; a body without a core is skipped). REQUIRES: cell.lo <=
// cell.hi. Cores are proven for reachable TCPs only (a validated config has
// no other in its workspaces). body_of (optional): (*body_of)[j] = the body
// index (DeltaRobot::Bodies order) core j lies in.
void CoreBodies(const DeltaRobot& robot, const TcpBox& cell, BodySet* out,
                std::array<int, kMaxBodies>* body_of = nullptr);

// The same in the robot's base frame B (before the mount transform):
// CoreBodies(...)->body[j] is robot.ToWorld(out_B->body[j]).
void CoreBodies_B(const DeltaRobot& robot, const TcpBox& cell, BodySet* out_B,
                  std::array<int, kMaxBodies>* body_of = nullptr);

}  // namespace ctab

#endif  // CTAB_BUILDER_SWEPT_CORE_BODIES_H_
