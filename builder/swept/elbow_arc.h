// The arc holding arm i's elbow over a TCP box, as the union of the
// elbow-angle intervals (ElbowAngleBounds) of its 4 x 4 x 4 sub-boxes: the
// union is tighter than one interval over the whole box (interval
// arithmetic's dependency problem), as in swept_bodies.cc step (1).
#ifndef CTAB_BUILDER_SWEPT_ELBOW_ARC_H_
#define CTAB_BUILDER_SWEPT_ELBOW_ARC_H_

#include "builder/swept/swept_bodies.h"
#include "common/model/delta_robot.h"

namespace ctab {

struct ElbowArc {
  double mid = 0;          // th_m
  double half_width = 0;   // hw: every elbow angle is within hw of th_m (mod 2 pi)
  double frame_slack = 0;  // the largest ElbowBounds::frame_slack of the sub-boxes
};

// False if no bound under pi exists: a sub-box gives the whole circle or an
// infinite frame slack, the union is pi wide or more, or no TCP of the box
// is reachable for this arm.
bool ElbowArcOver(const DeltaRobot& robot, int i, const TcpBox& cell, ElbowArc* out);

}  // namespace ctab

#endif  // CTAB_BUILDER_SWEPT_ELBOW_ARC_H_
