// Places the simulated cell: the belt line, the boxes and each robot's
// home inside its workspace, and the operating boxes that hold every path
// a robot can take (sim_state.h).
#include "runtime/sim/sim_state.h"

namespace ctab::sim::detail {

void Sim::SetUpCell() {
  const int n = static_cast<int>(config_.robots.size());
  robots_.resize(n);
  double y_lo = -1e9, y_hi = 1e9, z_lo = -1e9, z_hi = 1e9, x_lo = 1e9, x_hi = -1e9;
  for (int r = 0; r < n; ++r) {
    const RobotConfig& rc = config_.robots[r];
    Robot& rb = robots_[r];
    rb.mount = {rc.mount.position[0], rc.mount.position[1], rc.mount.position[2]};
    rb.cos_yaw = std::cos(rc.mount.yaw);
    rb.sin_yaw = std::sin(rc.mount.yaw);
    for (int i = 0; i < 3; ++i) {
      rb.ws_min[i] = rc.workspace.min[i] + kMargin;
      rb.ws_max[i] = rc.workspace.max[i] - kMargin;
    }
    rb.stats.name = rc.name;
    grids_.push_back({AxisGrid(rc.workspace.min[0], rc.workspace.max[0], config_.grid[0]),
                      AxisGrid(rc.workspace.min[1], rc.workspace.max[1], config_.grid[1]),
                      AxisGrid(rc.workspace.min[2], rc.workspace.max[2], config_.grid[2])});
    // World AABB of the (shrunk) box, from its corners.
    double bx_lo = 1e9, bx_hi = -1e9, by_lo = 1e9, by_hi = -1e9;
    for (int c = 0; c < 8; ++c) {
      Vec3 b = {c & 1 ? rb.ws_max[0] : rb.ws_min[0], c & 2 ? rb.ws_max[1] : rb.ws_min[1],
                c & 4 ? rb.ws_max[2] : rb.ws_min[2]};
      Vec3 w = rb.ToWorld(b);
      bx_lo = std::min(bx_lo, w[0]);
      bx_hi = std::max(bx_hi, w[0]);
      by_lo = std::min(by_lo, w[1]);
      by_hi = std::max(by_hi, w[1]);
    }
    y_lo = std::max(y_lo, by_lo);
    y_hi = std::min(y_hi, by_hi);
    z_lo = std::max(z_lo, rb.mount[2] + rb.ws_min[2]);
    z_hi = std::min(z_hi, rb.mount[2] + rb.ws_max[2]);
    x_lo = std::min(x_lo, bx_lo);
    x_hi = std::max(x_hi, bx_hi);
  }
  y_in_ = y_lo + 0.25 * (y_hi - y_lo);
  y_out_ = y_lo + 0.75 * (y_hi - y_lo);
  // Items are picked 2 cm above the bottom of the workspace, placed 4 cm
  // above it (into a box), carried at 2 cm below the top.
  z_pick_ = z_lo + 0.02;
  z_place_ = z_lo + 0.04;
  z_top_ = z_hi - 0.02;
  belt_x_start_ = x_lo - 0.05;
  belt_x_end_ = x_hi + 0.05;
  Vec3 centre{};
  for (const Robot& rb : robots_) {
    for (int i = 0; i < 3; ++i) centre[i] += rb.mount[i] / n;
  }
  for (int r = 0; r < n; ++r) {
    Robot& rb = robots_[r];
    // Pick range: where the belt line lies in the robot's box (1 mm scan:
    // works for any yaw).
    for (double x = belt_x_start_; x <= belt_x_end_; x += 0.001) {
      if (rb.Contains({x, y_in_, z_pick_})) {
        if (rb.pick_x_max < rb.pick_x_min) rb.pick_x_min = x;
        rb.pick_x_max = x;
      }
    }
    // Home: on the far side from the others' centre, 3/4 out to the edge
    // of the box, at the arch height. Box: the middle of the robot's own
    // part of the x range, on the output line.
    // dir: away from the centre along x, in the base frame (a robot turned
    // by yaw 180 has its base x against the world's).
    const double dx = rb.cos_yaw * (rb.mount[0] - centre[0]);
    double dir = std::abs(dx) < 1e-6 ? 0.0 : (dx > 0 ? 1.0 : -1.0);
    Vec3 home_B = {0, 0, z_top_ - rb.mount[2]};
    double half = 0.5 * (rb.ws_max[0] - rb.ws_min[0]);
    double mid = 0.5 * (rb.ws_max[0] + rb.ws_min[0]);
    home_B[0] = mid + dir * 0.75 * half;
    home_B[1] = 0.5 * (rb.ws_min[1] + rb.ws_max[1]);
    // Robots on both sides of the belt (mounts off the others' centre in
    // y): the home is also on the robot's own side, at the edge of its box
    // away from the belt.
    const double dy = rb.mount[1] - centre[1];
    if (std::abs(dy) > 1e-6) {
      Vec3 lo = home_B, hi = home_B;
      lo[1] = rb.ws_min[1];
      hi[1] = rb.ws_max[1];
      const double away_lo = (rb.ToWorld(lo)[1] - centre[1]) * dy;
      const double away_hi = (rb.ToWorld(hi)[1] - centre[1]) * dy;
      home_B[1] = away_lo > away_hi ? rb.ws_min[1] : rb.ws_max[1];
    }
    rb.home_W = rb.ToWorld(home_B);
    Vec3 box_B = {mid + dir * 0.4 * half, 0, 0};
    rb.box_W = rb.ToWorld(box_B);
    rb.box_W[1] = y_out_;
    // Robots on both sides of the belt: each box on its robot's own side,
    // half way from the belt to the home, not across the belt where the
    // robots facing it work.
    if (std::abs(dy) > 1e-6) rb.box_W[1] = 0.5 * (y_in_ + rb.home_W[1]);
    rb.box_W[2] = z_place_;
    rb.pos_W = rb.home_W;
    rb.seg = Still(rb.home_W, 0);
  }
  if (o_.shared_zone_picks) {
    std::vector<std::pair<double, double>> ranges;
    for (const Robot& rb : robots_) ranges.emplace_back(rb.pick_x_min, rb.pick_x_max);
    for (int r = 0; r < n; ++r) {
      double lo = 1e9, hi = -1e9;  // union of overlaps with the others
      for (int j = 0; j < n; ++j) {
        if (j == r) continue;
        double a = std::max(ranges[r].first, ranges[j].first);
        double b = std::min(ranges[r].second, ranges[j].second);
        if (a <= b) {
          lo = std::min(lo, a);
          hi = std::max(hi, b);
        }
      }
      if (lo <= hi) {
        robots_[r].pick_x_min = std::max(ranges[r].first, lo - 0.1);
        robots_[r].pick_x_max = std::min(ranges[r].second, hi + 0.1);
      }
    }
  }
  UpdateOperatingBoxes();
}

void Sim::UpdateOperatingBoxes() {
  for (Robot& rb : robots_) {
    Vec3 pts[4] = {{rb.pick_x_min, y_in_, z_pick_}, {rb.pick_x_max, y_in_, z_pick_},
                   rb.box_W, rb.home_W};
    rb.op_min = {1e9, 1e9, z_pick_};
    rb.op_max = {-1e9, -1e9, z_top_};
    for (const Vec3& p : pts) {
      for (int i = 0; i < 2; ++i) {
        // 0.03: the box slots sit 3 cm around the box centre.
        rb.op_min[i] = std::min(rb.op_min[i], p[i] - 0.03);
        rb.op_max[i] = std::max(rb.op_max[i], p[i] + 0.03);
      }
      rb.op_min[2] = std::min(rb.op_min[2], p[2]);
      rb.op_max[2] = std::max(rb.op_max[2], p[2]);
    }
    // Never beyond the (shrunk) workspace: yaw 0 or 180 degrees assumed
    // for this clamp (the shipped cells); other yaws keep the unclamped box.
    if (std::abs(rb.sin_yaw) < 1e-9) {
      for (int i = 0; i < 2; ++i) {
        double a = rb.mount[i] + rb.cos_yaw * rb.ws_min[i], b = rb.mount[i] + rb.cos_yaw * rb.ws_max[i];
        rb.op_min[i] = std::max(rb.op_min[i], std::min(a, b));
        rb.op_max[i] = std::min(rb.op_max[i], std::max(a, b));
      }
    }
  }
}

// Deadlock freedom rests on a lower robot at its home never blocking a
// higher robot anywhere it goes: check it with the table on a 7 x 7 x 3
// grid of each higher robot's operating box (point queries as zero-length
// motions). Every path of a robot stays in its operating box: the box holds
// its pick line, box slots and home, and arch / line paths are convex
// combinations of their end points and the arch top.
int Sim::CountHomeConflicts() {
  const int n = static_cast<int>(robots_.size());
  // Choose each lower robot's home among candidates on its far side (x
  // from the far edge inwards, z from top to bottom): the first with no
  // conflict, else the one with the fewest.
  for (int lo = 1; lo < n; ++lo) {
    Robot& rb = robots_[lo];
    Vec3 home_B = rb.ToBase(rb.home_W);
    Vec3 best = rb.home_W;
    int best_conflicts = 1 << 30;
    double dir = home_B[0] >= 0.5 * (rb.ws_min[0] + rb.ws_max[0]) ? 1.0 : -1.0;
    double far_x = dir > 0 ? rb.ws_max[0] : rb.ws_min[0];
    for (int ix = 0; ix < 4 && best_conflicts > 0; ++ix) {
      for (int iz = 0; iz < 5 && best_conflicts > 0; ++iz) {
        Vec3 b = home_B;
        b[0] = far_x - dir * 0.05 * ix;
        b[2] = rb.ws_max[2] - (rb.ws_max[2] - rb.ws_min[2]) * iz / 4.0;
        rb.home_W = rb.ToWorld(b);
        UpdateOperatingBoxes();
        int c = HomeConflicts(lo);
        if (c < best_conflicts) {
          best_conflicts = c;
          best = rb.home_W;
        }
      }
    }
    rb.home_W = best;
    rb.pos_W = best;
    rb.seg = Still(best, 0);
    UpdateOperatingBoxes();
  }
  // Where the homes cannot clear a higher robot's work (robots facing each
  // other across a belt: arms that meet whatever the TCPs), the higher
  // robot's pick range gives up, 2 cm at a time, its end towards the
  // others (the middle of the mounts), as long as 10 cm of it are left:
  // the deadlock freedom above needs every lower robot's home clear of the
  // higher robots' operating boxes.
  double centre_x = 0;
  for (const Robot& rb : robots_) centre_x += rb.mount[0] / n;
  for (int hi = 0; hi + 1 < n; ++hi) {
    Robot& rb = robots_[hi];
    const bool trim_max = 0.5 * (rb.pick_x_min + rb.pick_x_max) < centre_x;
    while (HomeConflictsOf(hi) > 0 && rb.pick_x_max - rb.pick_x_min > 0.12) {
      (trim_max ? rb.pick_x_max : rb.pick_x_min) += trim_max ? -0.02 : 0.02;
      UpdateOperatingBoxes();
    }
  }
  int conflicts = 0;
  for (int lo = 1; lo < n; ++lo) conflicts += HomeConflicts(lo);
  // Any priority order (priority_order.cc) needs the argument for every
  // pair both ways: each robot's box clear of every other robot's home.
  // The lowest robot's pick range is trimmed as the others' were; where
  // that does not clear it its range stays as it was and the cell keeps
  // config order; so does starvation_seconds 0 (nothing trimmed).
  any_order_ = false;
  if (!(o_.starvation_seconds > 0)) return conflicts;
  Robot& last = robots_[n - 1];
  const double keep_min = last.pick_x_min, keep_max = last.pick_x_max;
  const bool trim_max = 0.5 * (last.pick_x_min + last.pick_x_max) < centre_x;
  while (HomeConflictsOf(n - 1) > 0 && last.pick_x_max - last.pick_x_min > 0.12) {
    (trim_max ? last.pick_x_max : last.pick_x_min) += trim_max ? -0.02 : 0.02;
    UpdateOperatingBoxes();
  }
  any_order_ = true;
  for (int r = 0; r < n && any_order_; ++r) any_order_ = HomeConflictsOf(r) == 0;
  if (!any_order_) {
    last.pick_x_min = keep_min;
    last.pick_x_max = keep_max;
    UpdateOperatingBoxes();
  }
  return conflicts;
}

int Sim::HomeConflicts(int lo) {
  int conflicts = 0;
  for (int hi = 0; hi < lo; ++hi) conflicts += HomeConflictsOf(hi);
  return conflicts;
}

int Sim::HomeConflictsOf(int hi) {
  constexpr int kSetupAttempts = 20;
  const int n = static_cast<int>(robots_.size());
  int conflicts = 0;
  std::vector<double> tcp(3 * n);
  std::vector<Vec3> pos(n);
  {
    {
      for (int ix = 0; ix < 7; ++ix) {
        for (int iy = 0; iy < 7; ++iy) {
          for (int iz = 0; iz < 3; ++iz) {
            for (int r = 0; r < n; ++r) pos[r] = robots_[r].home_W;
            // Robots other than the pair stay at their homes.
            const Robot& h = robots_[hi];
            pos[hi] = {h.op_min[0] + (h.op_max[0] - h.op_min[0]) * ix / 6.0,
                       h.op_min[1] + (h.op_max[1] - h.op_min[1]) * iy / 6.0,
                       h.op_min[2] + (h.op_max[2] - h.op_min[2]) * iz / 2.0};
            PackBase(pos, tcp.data());
            MotionQuery q{tcp.data(), tcp.data()};
            // Setup, not a control cycle: a budget per query, and a query
            // left without an answer (a slow or briefly lost service) is
            // asked again before it counts as a conflict, so that a loaded
            // machine does not move the homes.
            for (int attempt = 0; attempt < kSetupAttempts; ++attempt) {
              backend_->BeginCycle();
              backend_->Run(&q, 1);
              if (q.status == CTAB_FREE || q.status == CTAB_COLLISION) break;
              if (setup_retries_left_ == 0) break;
              --setup_retries_left_;
              std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
            if (q.status != CTAB_FREE) ++conflicts;
          }
        }
      }
    }
  }
  return conflicts;
}


}  // namespace ctab::sim::detail
