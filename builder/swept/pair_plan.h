// Which pairs of robots a cell checks: the config's explicit list, or for
// `pairs: auto` every pair whose reach envelopes overlap. A reach envelope
// is built from cell-swept bodies (swept_bodies.h), so it provably holds
// every body at every reachable TCP: a pair it drops can never touch.
#ifndef CTAB_BUILDER_SWEPT_PAIR_PLAN_H_
#define CTAB_BUILDER_SWEPT_PAIR_PLAN_H_

#include <vector>

#include "common/model/cell.h"
#include "common/model/delta_robot.h"
#include "common/model/exact_check.h"

namespace ctab {

// The pairs a cell checks, lexicographic (a, b). REQUIRES: config validated;
// robots[r] built from config.robots[r].
std::vector<RobotPair> PlanPairs(const CellConfig& config, const std::vector<DeltaRobot>& robots);

// The exact checker of `config` over the pairs PlanPairs plans.
// REQUIRES: config validated.
ExactChecker MakeExactChecker(const CellConfig& config);

}  // namespace ctab

#endif  // CTAB_BUILDER_SWEPT_PAIR_PLAN_H_
