// The exact predictor: an idealised reference backend for ctab-sim
// (--exact-predictor). Every motion query (the straight step of every TCP
// from `from` to `to`, all robots at once) is decided by the exact model
// (common/model/exact_check.h) at fine steps: the configurations at
// s = i / n for i = 0..n, with n chosen so that no TCP moves more than
// kExactPredictorStep between two samples. It answers CTAB_COLLISION (and
// the pairs that collide at some sample) if any sample collides, else
// CTAB_FREE.
//
// A reference, not a safety mechanism: between two samples the bodies move
// up to a few millimetres and a collision shorter than that is not seen.
// What it measures is the best a predictor can do, the picks per minute a
// cell would make if every prediction were exact, against which a table's
// false alarms show up as lost picks (tests/bench/picks_bench.sh). The
// sim's own exact check of every executed cycle still judges the run.
#ifndef CTAB_RUNTIME_SIM_EXACT_PREDICTOR_H_
#define CTAB_RUNTIME_SIM_EXACT_PREDICTOR_H_

#include <memory>

#include "common/model/cell.h"
#include "runtime/sim/query_backend.h"

namespace ctab::sim {

// Largest TCP travel between two samples of a motion, metres: 1 mm, a
// quarter of the 4 mm a TCP moves in one 1 ms cycle at the sim's peak speed.
inline constexpr double kExactPredictorStep = 0.001;

// REQUIRES: config validated. Checks the pairs the builder plans for it
// (MakeExactChecker), so its pair masks use the table's pair order.
std::unique_ptr<QueryBackend> MakeExactPredictor(const CellConfig& config);

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_EXACT_PREDICTOR_H_
