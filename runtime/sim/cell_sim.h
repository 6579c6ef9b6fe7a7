// The simulated packaging cell behind ctab-sim: two or three Delta robots
// pick items from a moving input conveyor and place them into boxes, at a
// 1 kHz control cycle in simulated time.
//
// Cell layout (world frame W): the input conveyor runs along +x at
// y_in (a quarter of the way across the robots' common y range), the boxes
// stand at y_out (three quarters across), one box per robot in the middle
// of its own x range; items are picked at the bottom of the workspace and
// carried over an arch whose top is near the top of the workspace. Each
// robot has a home on its far side from its neighbours.
//
// The cycle. Every robot proposes its next TCP (its trajectory advanced by
// dt). Robots decide in priority order (config order, robot 0 highest,
// except that a robot gone SimOptions::starvation_seconds without a pick
// moves ahead until it picks: priority_order.cc):
//   A  the motion from the current TCPs to (higher robots' decided next,
//      this robot's proposal, lower robots' current) must be free;
//   B  (lower robots) the proposal must stay free while the higher robots
//      follow their plans over the next `lookahead` seconds;
// otherwise the robot holds (stays put). A question left without an answer
// (over DDS: a missed deadline, a lost service) makes the robot pause on
// its plan: no retreat, no replan, it goes on when answers come back. A
// higher-priority robot never
// holds for a lower one: if its step is blocked by a lower robot, that
// robot is forced to retreat toward its home (which is clear of the
// others) and the step is re-checked with the retreat; a lower robot that
// holds where a higher one is about to pass retreats on its own. Finally
// the whole step (all robots at once, current -> decided) is checked once
// more whenever it differs from the last query that was answered free, and
// if it is not free every robot holds: so every executed step was answered
// free by the table as one motion. A retreating robot whose way home is
// blocked too takes 1 mm escape steps (keeping its direction, never toward
// the higher robots). A higher robot still holds for a lower one when even
// the lower robot's retreat step does not clear its way (the table is
// conservative: 5 cm cells); these cycles are counted as "priority
// inversions" (~0.3% of the higher robot's cycles in the default cell) and
// end as the lower robot retreats or escapes. Every step is asked as a
// motion, also one that stays inside one grid cell (on a three-valued
// table a point query answers for its point, not for its cell).
//
// Ground truth: after every cycle the exact model checks the robots' TCPs
// (ExactChecker); any actual collision is counted and fails the run.
#ifndef CTAB_RUNTIME_SIM_CELL_SIM_H_
#define CTAB_RUNTIME_SIM_CELL_SIM_H_

#include <cstdint>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "runtime/sim/cycle_timing.h"
#include "runtime/sim/query_backend.h"

namespace ctab::sim {

struct SimOptions {
  double seconds = 10.0;     // simulated time
  double dt = 0.001;         // control cycle: 1 kHz
  bool realtime = false;     // pace cycles at wall-clock time
  uint64_t seed = 1;
  double belt_speed = 0.20;  // m/s, a typical infeed
  double v_max = 4.0;        // m/s peak TCP speed (industrial Delta robots: up to ~10)
  double item_period = 0.35; // mean seconds between items (uniform 0.5x-1.5x): ~170/min
  double lookahead = 0.08;   // s of the higher robots' plans checked by B
  double grip_time = 0.06;   // s following the belt while the gripper closes
  double release_time = 0.05;
  int box_capacity = 4;
  // Stress mode: every robot picks only within 0.1 m of where its pick
  // range overlaps a neighbour's, so the robots work in the shared zone all
  // the time (tests use it to make sure the robots would collide without
  // the table).
  bool shared_zone_picks = false;
  // A robot that has gone this long without a pick decides before the
  // robots that have not (the longest waiting first) until it picks, so
  // that no robot starves behind higher ones; 0: config order always.
  // Only in a cell where every robot's home is clear of every other
  // robot's operating box (see cell_layout.cc); others keep config order.
  double starvation_seconds = 0.5;
};

struct RobotStats {
  std::string name;
  int picks = 0;
  int missed = 0;        // claimed items it did not get in time
  int boxes = 0;         // boxes filled
  uint64_t hold_cycles = 0;
  uint64_t hold_events = 0;     // maximal runs of held cycles
  uint64_t retreat_cycles = 0;
  uint64_t priority_inversions = 0;  // cycles it held because of a lower robot
  uint64_t escape_steps = 0;  // sideways steps when the way home was blocked
  uint64_t unanswered_holds = 0;  // cycles it paused for a question without an answer
  uint64_t promotions = 0;  // times it moved ahead of the order for its wait
};

struct SimReport {
  std::vector<RobotStats> robots;
  uint64_t cycles = 0;
  double seconds = 0;
  double wall_seconds = 0;
  uint64_t queries = 0;
  uint64_t predicted_collisions = 0;  // answers CTAB_COLLISION
  uint64_t query_errors = 0;          // negative answers / no answer
  // Cycles during which the service was lost at any time (its queries
  // then answered unknown at once: those robots held).
  uint64_t safe_state_cycles = 0;
  CycleTiming timing;                 // periods only when paced (realtime)
  uint64_t fallback_holds = 0;        // cycles where the final check failed
  uint64_t actual_collisions = 0;     // exact model: must be 0
  std::string first_collision;
  int items_spawned = 0;
  int items_lost = 0;                 // left the conveyor unpicked
  int home_conflicts = 0;             // startup check of the homes (see .cc)
  std::string backend;
};

// REQUIRES: config validated; backend answers for this config's table.
SimReport RunCellSim(const CellConfig& config, QueryBackend* backend, const SimOptions& options);

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_CELL_SIM_H_
