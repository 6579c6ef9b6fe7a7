// ctab-sim --compare-exact: the cell runs on the backend's answers (a table
// in process or over DDS) while every answered motion query is also put to
// the exact predictor (exact_predictor.h), and the two are counted against
// each other: the table's false alarms (collision where the predictor
// finds the motion free) in the sim's own queries, which is what turns into
// lost picks, and motions the table answers free where the predictor finds
// a collision (at the predictor's 1 mm steps; a rigorous table has none).
// Queries without an answer (unknown, errors) are not compared. The
// predictor's time is not in the backend's latencies.
//
// Thread safety: one thread, like the backend it wraps.
#ifndef CTAB_RUNTIME_SIM_EXACT_COMPARISON_H_
#define CTAB_RUNTIME_SIM_EXACT_COMPARISON_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/model/cell.h"
#include "runtime/sim/query_backend.h"

namespace ctab::sim {

class ExactComparison : public WrappingBackend {
 public:
  // REQUIRES: config validated; inner outlives this.
  ExactComparison(QueryBackend* inner, const CellConfig& config);

  void Run(MotionQuery* queries, int n) override;

  uint64_t compared() const { return compared_; }
  uint64_t exact_free() const { return exact_free_; }      // of the compared
  uint64_t false_alarms() const { return false_alarms_; }  // table collision, predictor free
  uint64_t free_but_exact_collides() const { return free_but_collides_; }

 private:
  std::unique_ptr<QueryBackend> exact_;
  std::vector<MotionQuery> copy_;
  uint64_t compared_ = 0, exact_free_ = 0, false_alarms_ = 0, free_but_collides_ = 0;
};

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_EXACT_COMPARISON_H_
