#include "runtime/sim/cell_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>

#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "runtime/sim/trajectory.h"
#include "common/grid.h"
#include "ctab/ctab.h"

namespace ctab::sim {

namespace {

// Keep every target this far inside the workspace box: the table's grid
// covers the closed box, and a margin keeps rounding from ever stepping out.
constexpr double kMargin = 0.01;
// A pick succeeds if the TCP is this close (xy) to the item on arrival.
constexpr double kPickTolerance = 0.01;

struct Item {
  double x0 = 0, t0 = 0;
  int claimed_by = -1;
  bool gone = false;  // picked or lost
  double XAt(double t, double belt) const { return x0 + belt * (t - t0); }
};

enum class Phase { kIdle, kToPick, kGrip, kToPlace, kRelease, kToHome };

struct Robot {
  // Frames: p_W = m + Rz(yaw) p_B.
  Vec3 mount{};
  double cos_yaw = 1, sin_yaw = 0;
  Vec3 ws_min{}, ws_max{};  // base frame, shrunk by kMargin
  Vec3 home_W{}, box_W{};
  Vec3 op_min{}, op_max{};  // world box holding every path of this robot
  double pick_x_min = 0, pick_x_max = -1;  // world x range on the belt line

  Phase phase = Phase::kIdle;
  Segment seg;
  double seg_t = 0;  // time along seg
  int item = -1;
  int slot = 0;
  bool retreating = false;
  bool replan = false;
  bool held_last = false;
  Vec3 retreat_resume{};  // where a carried item goes after a retreat
  bool escaped = false;   // this cycle's move was an escape step
  Vec3 escape_dir{};      // direction of the last escape step
  Vec3 pos_W{};
  RobotStats stats;

  Vec3 ToBase(const Vec3& p_W) const {
    double dx = p_W[0] - mount[0], dy = p_W[1] - mount[1];
    return {cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy, p_W[2] - mount[2]};
  }
  Vec3 ToWorld(const Vec3& p_B) const {
    return {mount[0] + cos_yaw * p_B[0] - sin_yaw * p_B[1],
            mount[1] + sin_yaw * p_B[0] + cos_yaw * p_B[1], mount[2] + p_B[2]};
  }
  bool Contains(const Vec3& p_W) const {
    Vec3 b = ToBase(p_W);
    for (int i = 0; i < 3; ++i) {
      if (!(b[i] >= ws_min[i] && b[i] <= ws_max[i])) return false;
    }
    return true;
  }
};

class Sim {
 public:
  Sim(const CellConfig& config, QueryBackend* backend, const SimOptions& o)
      : config_(config), backend_(backend), o_(o), checker_(MakeExactChecker(config)), rng_(o.seed) {}

  SimReport Run();

 private:
  void SetUpCell();
  void UpdateOperatingBoxes();
  int CountHomeConflicts();
  int HomeConflicts(int lo);
  double ArchTop() const { return z_top_; }
  Segment Arch(const Vec3& from, const Vec3& to) const {
    Segment s;
    s.kind = Segment::kArch;
    s.p0 = from;
    s.p1 = to;
    s.z_top = z_top_;
    double travel = std::hypot(to[0] - from[0], to[1] - from[1]) +
                    std::max(0.0, z_top_ - from[2]) + std::max(0.0, z_top_ - to[2]);
    s.duration = MoveDuration(travel, o_.v_max);
    return s;
  }
  Segment Still(const Vec3& at, double d) const {
    Segment s;
    s.kind = Segment::kStill;
    s.p0 = s.p1 = at;
    s.duration = d;
    return s;
  }
  bool SeekItem(int r);
  void StartRetreat(Robot& rb);
  void Advance(int r, bool moved);
  Vec3 Proposal(int r);
  void PackBase(const std::vector<Vec3>& p_W, double* out) const {
    for (size_t r = 0; r < robots_.size(); ++r) {
      Vec3 b = robots_[r].ToBase(p_W[r]);
      out[3 * r] = b[0];
      out[3 * r + 1] = b[1];
      out[3 * r + 2] = b[2];
    }
  }
  // True if every robot's TCP lies in the same grid cell (common/grid.h,
  // the runtime's own mapping) at `from` and at `to`: the straight motion
  // then stays inside one closed 6D cell per pair, which the table marks
  // colliding iff any configuration in it can collide, so the answer at
  // `from` alone covers the whole motion (a cheap shortcut; the deadlock
  // once seen next to a cell boundary was a real crossing into a colliding
  // cell and is handled by escape steps).
  bool SameCells(const double* from, const double* to) const {
    for (size_t r = 0; r < robots_.size(); ++r) {
      for (int i = 0; i < 3; ++i) {
        const AxisGrid& g = grids_[r][i];
        double a = from[3 * r + i], b = to[3 * r + i];
        if (!g.Contains(a) || !g.Contains(b) || g.CellOf(a) != g.CellOf(b)) return false;
      }
    }
    return true;
  }
  // Runs queries, updates counters.
  void RunQueries(MotionQuery* q, int n) {
    for (int i = 0; i < n; ++i) {
      if (q[i].from != q[i].to && SameCells(q[i].from, q[i].to)) q[i].to = q[i].from;
    }
    backend_->Run(q, n);
    for (int i = 0; i < n; ++i) {
      ++report_.queries;
      if (q[i].status == CTAB_COLLISION) ++report_.predicted_collisions;
      if (q[i].status < 0) ++report_.query_errors;
    }
  }
  // Bit k of a pair mask -> robots (exact checker's pair order = table's).
  bool PairInvolves(uint64_t mask, int a, int b) const {
    const auto& pairs = checker_.pairs();
    for (size_t k = 0; k < pairs.size() && k < 64; ++k) {
      if (!(mask >> k & 1)) continue;
      if ((pairs[k].a == a && pairs[k].b == b) || (pairs[k].a == b && pairs[k].b == a)) return true;
    }
    return false;
  }

  const CellConfig& config_;
  QueryBackend* backend_;
  SimOptions o_;
  ExactChecker checker_;
  std::mt19937_64 rng_;
  std::vector<Robot> robots_;
  std::vector<std::array<AxisGrid, 3>> grids_;  // per robot, the table's grid
  std::vector<Item> items_;
  double t_ = 0;
  double next_spawn_ = 0;
  double y_in_ = 0, y_out_ = 0, z_pick_ = 0, z_place_ = 0, z_top_ = 0;
  double belt_x_start_ = 0, belt_x_end_ = 0;
  SimReport report_;
  bool trace_ = std::getenv("CTAB_SIM_TRACE") != nullptr;
};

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
    double dx = rb.mount[0] - centre[0];
    double dir = std::abs(dx) < 1e-6 ? 0.0 : (dx > 0 ? 1.0 : -1.0);
    Vec3 home_B = {0, 0, z_top_ - rb.mount[2]};
    double half = 0.5 * (rb.ws_max[0] - rb.ws_min[0]);
    double mid = 0.5 * (rb.ws_max[0] + rb.ws_min[0]);
    home_B[0] = mid + dir * 0.75 * half;
    home_B[1] = 0.5 * (rb.ws_min[1] + rb.ws_max[1]);
    rb.home_W = rb.ToWorld(home_B);
    Vec3 box_B = {mid + dir * 0.4 * half, 0, 0};
    rb.box_W = rb.ToWorld(box_B);
    rb.box_W[1] = y_out_;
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
  int conflicts = 0;
  for (int lo = 1; lo < n; ++lo) conflicts += HomeConflicts(lo);
  return conflicts;
}

int Sim::HomeConflicts(int lo) {
  const int n = static_cast<int>(robots_.size());
  int conflicts = 0;
  std::vector<double> tcp(3 * n);
  std::vector<Vec3> pos(n);
  {
    for (int hi = 0; hi < lo; ++hi) {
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
            backend_->Run(&q, 1);
            if (q.status != CTAB_FREE) ++conflicts;
          }
        }
      }
    }
  }
  return conflicts;
}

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

SimReport Sim::Run() {
  SetUpCell();
  const int n = static_cast<int>(robots_.size());
  report_.backend = backend_->Describe();
  report_.home_conflicts = CountHomeConflicts();
  // A running line: the belt is already full of items at t = 0 (as if they
  // had been arriving for one belt length's travel time).
  next_spawn_ = -(belt_x_end_ - belt_x_start_) / o_.belt_speed;
  std::uniform_real_distribution<double> jitter(0.5, 1.5);
  const uint64_t cycles = static_cast<uint64_t>(std::llround(o_.seconds / o_.dt));
  std::vector<Vec3> cur(n), next(n), prop(n), future(n), retreat(n);
  std::vector<double> curB(3 * n), toA(3 * n), fromB(3 * n), toB(3 * n), fromC(3 * n),
      toC(3 * n), last_free(3 * n), finalB(3 * n), toX(3 * n);
  std::vector<char> forced(n), moved(n);
  auto wall0 = std::chrono::steady_clock::now();

  for (uint64_t c = 0; c < cycles; ++c) {
    t_ = static_cast<double>(c) * o_.dt;
    // Conveyor: spawn and lose items.
    while (next_spawn_ <= t_) {
      Item it;
      it.x0 = belt_x_start_;
      it.t0 = next_spawn_;
      items_.push_back(it);
      ++report_.items_spawned;
      next_spawn_ += o_.item_period * jitter(rng_);
    }
    for (Item& it : items_) {
      if (!it.gone && it.claimed_by < 0 && it.XAt(t_, o_.belt_speed) > belt_x_end_) {
        it.gone = true;
        ++report_.items_lost;
      }
    }
    // Idle robots look for work every cycle (cheap: a handful of items).
    for (int r = 0; r < n; ++r) {
      Robot& rb = robots_[r];
      if (rb.phase == Phase::kIdle && !rb.retreating && !SeekItem(r) &&
          Distance(rb.pos_W, rb.home_W) > 1e-6) {
        rb.seg = Arch(rb.pos_W, rb.home_W);
        rb.seg_t = 0;
        rb.phase = Phase::kToHome;
      }
    }
    for (int r = 0; r < n; ++r) {
      cur[r] = robots_[r].pos_W;
      forced[r] = 0;
      moved[r] = 0;
    }
    PackBase(cur, curB.data());
    bool have_free = false;
    for (int k = 0; k < n; ++k) {
      Robot& rb = robots_[k];
      if (forced[k]) StartRetreat(rb);
      prop[k] = Proposal(k);
      // A: this step with the higher robots' decisions, the lower ones still.
      std::vector<Vec3> a = cur;
      for (int j = 0; j < k; ++j) a[j] = next[j];
      a[k] = prop[k];
      PackBase(a, toA.data());
      MotionQuery q[3];
      int nq = 1;
      q[0] = {curB.data(), toA.data()};
      if (k > 0) {
        // B and C: the higher robots' plans over the lookahead, with this
        // robot at its proposal (B) or where it is (C).
        std::vector<Vec3> f = a, g = a;
        for (int j = 0; j < k; ++j) {
          const Robot& h = robots_[j];
          double tj = h.seg_t + o_.lookahead;
          g[j] = h.seg.At(tj);
        }
        PackBase(f, fromB.data());
        PackBase(g, toB.data());
        f[k] = cur[k];
        g[k] = cur[k];
        PackBase(f, fromC.data());
        PackBase(g, toC.data());
        q[1] = {fromB.data(), toB.data()};
        q[2] = {fromC.data(), toC.data()};
        nq = 3;
      }
      RunQueries(q, nq);
      bool a_free = q[0].status == CTAB_FREE;
      // A retreat moves out of the higher robots' way: only A applies.
      bool b_free = k == 0 || rb.retreating || q[1].status == CTAB_FREE;
      if (a_free && b_free) {
        next[k] = prop[k];
        moved[k] = 1;
        last_free = toA;
        have_free = true;
        continue;
      }
      // Blocked. By a lower robot's current position? Then it must go.
      bool lower_blocks = false;
      if (!a_free && q[0].status == CTAB_COLLISION) {
        for (int j = k + 1; j < n; ++j) {
          if (PairInvolves(q[0].pairs, k, j)) {
            forced[j] = 1;
            lower_blocks = true;
          }
        }
      }
      if (lower_blocks && b_free) {
        std::vector<Vec3> x = a;
        for (int j = k + 1; j < n; ++j) {
          if (!forced[j]) continue;
          StartRetreat(robots_[j]);
          x[j] = robots_[j].seg.At(robots_[j].seg_t + o_.dt);
        }
        PackBase(x, toX.data());
        MotionQuery qx{curB.data(), toX.data()};
        RunQueries(&qx, 1);
        if (qx.status == CTAB_FREE) {
          next[k] = prop[k];
          moved[k] = 1;
          continue;  // last_free not updated: the lower robots decide later
        }
        ++rb.stats.priority_inversions;
        if (trace_ && rb.stats.priority_inversions < 5) {
          std::fprintf(stderr, "t=%.3f robot %d blocked by lower: qx=%d\n", t_, k, qx.status);
          for (int r = 0; r < n; ++r) {
            std::fprintf(stderr, "   r%d cur %.3f %.3f %.3f x %.3f %.3f %.3f phase %d retreat %d\n", r,
                         cur[r][0], cur[r][1], cur[r][2], x[r][0], x[r][1], x[r][2],
                         static_cast<int>(robots_[r].phase), robots_[r].retreating);
          }
        }
      }
      // Hold. If holding here is unsafe for the near future, retreat.
      next[k] = cur[k];
      if (trace_ && k > 0 && rb.stats.hold_cycles % 5000 == 1) {
        MotionQuery qc{curB.data(), curB.data()};
        backend_->Run(&qc, 1);
        std::fprintf(stderr, "   point query at current: %d same %d; cur:", qc.status, SameCells(curB.data(), toA.data()));
        for (int i = 0; i < 3 * n; ++i) std::fprintf(stderr, " %.4f", curB[i]);
        std::fprintf(stderr, "\n   toA:");
        for (int i = 0; i < 3 * n; ++i) std::fprintf(stderr, " %.4f", toA[i]);
        std::fprintf(stderr, "\n   cells from/to:");
        for (int i = 0; i < 3 * n; ++i) std::fprintf(stderr, " %u/%u(%.3g)", grids_[i / 3][i % 3].CellOf(curB[i]), grids_[i / 3][i % 3].CellOf(toA[i]), toA[i] - curB[i]);
        std::fprintf(stderr, "\n");
        std::fprintf(stderr, "t=%.3f robot %d holds: A=%d B=%d C=%d retreating %d seg_t %.4f dur %.4f\n", t_, k,
                     q[0].status, nq > 1 ? q[1].status : 9, nq > 2 ? q[2].status : 9, rb.retreating,
                     rb.seg_t, rb.seg.duration);
      }
      // Robot k alone takes `step` (the others as in `a`) if that motion is
      // free: then its next position, and the last query answered free.
      auto take_if_free = [&](const Vec3& step) {
        std::vector<Vec3> x = a;
        x[k] = step;
        PackBase(x, toX.data());
        MotionQuery qx{curB.data(), toX.data()};
        RunQueries(&qx, 1);
        if (qx.status != CTAB_FREE) return false;
        next[k] = step;
        moved[k] = 1;
        last_free = toX;
        have_free = true;
        return true;
      };
      if (k > 0 && q[2].status != CTAB_FREE && !rb.retreating) {
        StartRetreat(rb);
        if (take_if_free(rb.seg.At(rb.seg_t + o_.dt))) continue;
      }
      // A retreating robot whose straight way home is blocked too (the
      // table is conservative near cell boundaries) escapes sideways: the
      // first free step among "away from the higher robots", up, down and
      // the four horizontal directions. Without this the two robots could
      // wait for each other forever.
      if (k > 0 && rb.retreating && !moved[k]) {
        Vec3 away{};
        for (int j = 0; j < k; ++j) {
          for (int i = 0; i < 2; ++i) away[i] += cur[k][i] - cur[j][i];
        }
        double len = std::hypot(away[0], away[1]);
        // The last escape direction first (an escape that keeps changing
        // direction goes nowhere), then the others; directions that bring
        // it closer to the higher robots (in xy) are not tried.
        const Vec3 dirs[8] = {rb.escape_dir,
                              len > 0 ? Vec3{away[0] / len, away[1] / len, 0} : Vec3{0, 0, 1},
                              {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
        // 1 m/s escape speed: 1 mm per cycle, enough to leave a 1.6 cm
        // z cell in a few tens of cycles.
        constexpr double kEscapeStep = 0.001;
        for (const Vec3& d : dirs) {
          if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
          if (len > 0 && d[0] * away[0] + d[1] * away[1] < 0) continue;
          Vec3 step = {cur[k][0] + kEscapeStep * d[0], cur[k][1] + kEscapeStep * d[1],
                       cur[k][2] + kEscapeStep * d[2]};
          if (!rb.Contains(step)) continue;
          if (take_if_free(step)) {
            rb.escaped = true;
            rb.escape_dir = d;
            ++rb.stats.escape_steps;
            break;
          }
        }
        if (moved[k]) continue;
      }
      if (!rb.retreating) rb.replan = true;
    }
    // Final check of the whole step unless it is exactly a query answered free.
    PackBase(next, finalB.data());
    bool any_move = std::any_of(moved.begin(), moved.end(), [](char m) { return m != 0; });
    if (any_move && !(have_free && last_free == finalB)) {
      MotionQuery qf{curB.data(), finalB.data()};
      RunQueries(&qf, 1);
      if (qf.status != CTAB_FREE) {
        ++report_.fallback_holds;
        for (int r = 0; r < n; ++r) {
          if (moved[r] && r == 0) ++robots_[r].stats.priority_inversions;
          moved[r] = 0;
          next[r] = cur[r];
        }
      }
    }
    // Execute.
    for (int r = 0; r < n; ++r) {
      Robot& rb = robots_[r];
      rb.pos_W = next[r];
      if (!moved[r]) {
        ++rb.stats.hold_cycles;
        if (!rb.held_last) ++rb.stats.hold_events;
      }
      if (moved[r] && rb.retreating) ++rb.stats.retreat_cycles;
      rb.held_last = !moved[r];
    }
    t_ = static_cast<double>(c + 1) * o_.dt;
    for (int r = 0; r < n; ++r) Advance(r, moved[r] != 0);
    // Ground truth at the new positions.
    PackBase(next, finalB.data());
    ExactAnswer ex = checker_.Check(finalB.data());
    if (ex.kind == AnswerKind::kCollision) {
      if (report_.actual_collisions++ == 0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "t=%.3f s: ", t_);
        report_.first_collision = buf + checker_.Format(ex);
      }
    }
    ++report_.cycles;
    if (trace_ && c % 2000 == 0) {
      for (int r = 0; r < n; ++r) {
        const Robot& rb = robots_[r];
        std::fprintf(stderr, "T %.1f r%d phase %d retreat %d pos %.3f %.3f %.3f item %d seg kind %d t %.3f/%.3f pick [%.3f %.3f]\n", t_, r,
                     static_cast<int>(rb.phase), rb.retreating, rb.pos_W[0], rb.pos_W[1], rb.pos_W[2], rb.item,
                     static_cast<int>(rb.seg.kind), rb.seg_t, rb.seg.duration, rb.pick_x_min, rb.pick_x_max);
      }
    }
    if (o_.realtime) {
      std::this_thread::sleep_until(wall0 + std::chrono::nanoseconds(static_cast<int64_t>(
                                                t_ * 1e9)));
    }
  }
  report_.seconds = static_cast<double>(cycles) * o_.dt;
  report_.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (const Robot& rb : robots_) report_.robots.push_back(rb.stats);
  return report_;
}

}  // namespace

SimReport RunCellSim(const CellConfig& config, QueryBackend* backend, const SimOptions& options) {
  Sim sim(config, backend, options);
  return sim.Run();
}

}  // namespace ctab::sim
