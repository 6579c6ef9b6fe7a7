// The state of the simulated cell behind RunCellSim (cell_sim.h): the belt's
// items, each robot's frames, workspace, operating box and pick-and-place
// phase, and the Sim that steps them at the control cycle. Internal to
// runtime/sim: cell_layout.cc places the cell, robot_motion.cc moves the
// robots, cell_sim.cc runs the loop and asks the collision questions.
#ifndef CTAB_RUNTIME_SIM_SIM_STATE_H_
#define CTAB_RUNTIME_SIM_SIM_STATE_H_

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>

#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "runtime/sim/cell_sim.h"
#include "runtime/sim/query_backend.h"
#include "runtime/sim/trajectory.h"
#include "common/grid.h"
#include "ctab/ctab.h"

namespace ctab::sim::detail {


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
  // Sampled points of the higher robots' operating boxes where the table
  // does not answer free with every other robot at home: over robots
  // hi < lo, or of robot hi alone.
  int HomeConflicts(int lo);
  int HomeConflictsOf(int hi);
  // The priority order of this cycle (order_, priority_order.cc): a robot
  // that has gone starvation_seconds without a pick moves ahead of the
  // others, the longest waiting first, until its next pick.
  void UpdatePriorities();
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
  // Runs queries, updates counters.
  // Every step is asked as the motion it is, also within one grid cell: a
  // point query stands for its whole cell only on a two-valued table (a
  // three-valued one answers boundary cells at the point itself).
  void RunQueries(MotionQuery* q, int n) {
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
  std::vector<int> order_;           // robot indices, highest priority first
  std::vector<double> waiting_since_;  // per robot: its last pick (or the start)
  std::vector<int> picks_seen_;        // per robot: picks at the last update
  std::vector<char> promoted_;         // per robot: ahead of the order for its wait
  bool any_order_ = false;  // every home clear of every other robot's work
  std::vector<std::array<AxisGrid, 3>> grids_;  // per robot, the table's grid
  std::vector<Item> items_;
  double t_ = 0;
  double next_spawn_ = 0;
  double y_in_ = 0, y_out_ = 0, z_pick_ = 0, z_place_ = 0, z_top_ = 0;
  double belt_x_start_ = 0, belt_x_end_ = 0;
  SimReport report_;
  bool trace_ = std::getenv("CTAB_SIM_TRACE") != nullptr;
  // Repeated setup queries left without an answer, for the whole setup (at
  // ~1.5 ms each: without any server the setup waits well under a second).
  int setup_retries_left_ = 400;
};

}  // namespace ctab::sim::detail

#endif  // CTAB_RUNTIME_SIM_SIM_STATE_H_
