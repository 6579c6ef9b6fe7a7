#include "runtime/sim/exact_comparison.h"

#include "ctab/ctab.h"
#include "runtime/sim/exact_predictor.h"

namespace ctab::sim {

ExactComparison::ExactComparison(QueryBackend* inner, const CellConfig& config)
    : WrappingBackend(inner), exact_(MakeExactPredictor(config)) {}

void ExactComparison::Run(MotionQuery* q, int n) {
  inner_->Run(q, n);
  copy_.assign(q, q + n);
  exact_->Run(copy_.data(), n);
  for (int i = 0; i < n; ++i) {
    const int t = q[i].status, e = copy_[i].status;
    if ((t != CTAB_FREE && t != CTAB_COLLISION) || (e != CTAB_FREE && e != CTAB_COLLISION)) continue;
    ++compared_;
    if (e == CTAB_FREE) ++exact_free_;
    if (t == CTAB_COLLISION && e == CTAB_FREE) ++false_alarms_;
    if (t == CTAB_FREE && e == CTAB_COLLISION) ++free_but_collides_;
  }
}

}  // namespace ctab::sim
