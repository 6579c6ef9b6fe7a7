// Each robot's pick-and-place behaviour in the simulated cell: claiming an
// item, the next proposed TCP along its segment, retreats, and the phase
// changes once a move was allowed or held (sim_state.h).
#include "runtime/sim/sim_state.h"

namespace ctab::sim::detail {

bool Sim::SeekItem(int r) {
  Robot& rb = robots_[r];
  int best = -1;
  double best_x = -1e9;
  Segment best_seg;
  for (size_t i = 0; i < items_.size(); ++i) {
    Item& it = items_[i];
    if (it.gone || it.claimed_by >= 0) continue;
    double x_now = it.XAt(t_, o_.belt_speed);
    if (x_now > rb.pick_x_max) continue;
    // Intercept: the arrival time depends on where the item will be.
    double T = 0.3;
    Segment s;
    for (int iter = 0; iter < 4; ++iter) {
      Vec3 target = {x_now + o_.belt_speed * T, y_in_, z_pick_};
      s = Arch(rb.pos_W, target);
      T = s.duration;
    }
    double x_pick = s.p1[0];
    double x_done = x_pick + o_.belt_speed * o_.grip_time;
    if (x_pick < rb.pick_x_min || x_done > rb.pick_x_max) continue;
    if (!rb.Contains(s.p1) || !rb.Contains({x_done, y_in_, z_pick_})) continue;
    // Robot 0 (first along the belt) takes the most downstream item it can
    // still catch, the others the one they reach soonest: both policies
    // bring the robots into the shared zone, where their ranges overlap.
    double score = r == 0 ? x_now : -s.duration;
    if (score > best_x) {
      best_x = score;
      best = static_cast<int>(i);
      best_seg = s;
    }
  }
  if (best < 0) return false;
  items_[best].claimed_by = r;
  rb.item = best;
  rb.phase = Phase::kToPick;
  rb.seg = best_seg;
  rb.seg_t = 0;
  return true;
}

void Sim::StartRetreat(Robot& rb) {
  if (rb.retreating) return;
  rb.retreating = true;
  // What the retreat does to the task: an approach or a grip in progress
  // is abandoned (the item stays on the belt for someone else), a release
  // in progress completes, a carried item is placed after the retreat.
  if (rb.phase == Phase::kToPick || rb.phase == Phase::kGrip) {
    items_[rb.item].claimed_by = -1;
    rb.item = -1;
    ++rb.stats.missed;
    rb.phase = Phase::kIdle;
  } else if (rb.phase == Phase::kRelease) {
    ++rb.stats.picks;
    rb.item = -1;
    if (++rb.slot == o_.box_capacity) {
      rb.slot = 0;
      ++rb.stats.boxes;
    }
    rb.phase = Phase::kIdle;
  } else if (rb.phase == Phase::kToHome) {
    rb.phase = Phase::kIdle;
  }
  rb.retreat_resume = rb.phase == Phase::kToPlace ? rb.seg.p1 : rb.home_W;
  Segment s;
  s.kind = Segment::kLine;
  s.p0 = rb.pos_W;
  s.p1 = rb.home_W;
  s.duration = MoveDuration(Distance(rb.pos_W, rb.home_W), o_.v_max);
  rb.seg = s;
  rb.seg_t = 0;
}

// The robot's intended next position (no side effects beyond replanning).
Vec3 Sim::Proposal(int r) {
  Robot& rb = robots_[r];
  if (rb.replan && !rb.retreating) {
    rb.replan = false;
    if (rb.phase == Phase::kToPick && rb.item >= 0) {
      // Re-intercept the claimed item from here after a hold.
      Item& it = items_[rb.item];
      it.claimed_by = -1;
      rb.item = -1;
      rb.phase = Phase::kIdle;
      if (!SeekItem(r)) {
        ++rb.stats.missed;
        rb.seg = Still(rb.pos_W, 0);
      }
    } else if (rb.phase == Phase::kToPlace) {
      rb.seg = Arch(rb.pos_W, rb.seg.p1);
      rb.seg_t = 0;
    }
  }
  return rb.seg.At(rb.seg_t + o_.dt);
}

// Moves the robot's plan forward after a decided cycle.
void Sim::Advance(int r, bool moved) {
  Robot& rb = robots_[r];
  if (!moved) return;
  if (rb.escaped) {
    // The escape step left the retreat path: retreat afresh from here.
    rb.escaped = false;
    rb.retreating = false;
    Phase keep = rb.phase;
    Vec3 resume = rb.retreat_resume;
    StartRetreat(rb);
    rb.phase = keep;
    rb.retreat_resume = resume;
    return;
  }
  rb.seg_t += o_.dt;
  if (rb.seg_t + 1e-12 < rb.seg.duration) return;
  // Segment finished: next phase.
  if (rb.retreating) {
    rb.retreating = false;  // at home: resume from here
    rb.seg_t = 0;
    if (rb.phase == Phase::kToPlace) {
      rb.seg = Arch(rb.pos_W, rb.retreat_resume);
    } else {
      rb.phase = Phase::kIdle;
      rb.seg = Still(rb.pos_W, 0);
    }
    return;
  }
  switch (rb.phase) {
    case Phase::kToPick: {
      Item& it = items_[rb.item];
      double dx = it.XAt(t_, o_.belt_speed) - rb.pos_W[0];
      double dy = y_in_ - rb.pos_W[1];
      if (!it.gone && std::hypot(dx, dy) <= kPickTolerance) {
        Segment s;
        s.kind = Segment::kTrack;
        s.p0 = rb.pos_W;
        s.v = {o_.belt_speed, 0, 0};
        s.duration = o_.grip_time;
        rb.seg = s;
        rb.phase = Phase::kGrip;
      } else {
        it.claimed_by = -1;
        rb.item = -1;
        ++rb.stats.missed;
        rb.phase = Phase::kIdle;
        rb.seg = Still(rb.pos_W, 0);
      }
      break;
    }
    case Phase::kGrip: {
      items_[rb.item].gone = true;
      Vec3 slot = rb.box_W;
      slot[0] += (rb.slot & 1) ? 0.03 : -0.03;
      slot[1] += (rb.slot & 2) ? 0.03 : -0.03;
      rb.seg = Arch(rb.pos_W, slot);
      rb.phase = Phase::kToPlace;
      break;
    }
    case Phase::kToPlace:
      rb.seg = Still(rb.pos_W, o_.release_time);
      rb.phase = Phase::kRelease;
      break;
    case Phase::kRelease:
      ++rb.stats.picks;
      rb.item = -1;
      if (++rb.slot == o_.box_capacity) {
        rb.slot = 0;
        ++rb.stats.boxes;
      }
      rb.phase = Phase::kIdle;
      rb.seg = Still(rb.pos_W, 0);
      break;
    case Phase::kToHome:
    case Phase::kIdle:
      rb.phase = Phase::kIdle;
      rb.seg = Still(rb.pos_W, 0);
      break;
  }
  rb.seg_t = 0;
}


}  // namespace ctab::sim::detail
