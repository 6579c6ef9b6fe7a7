#include "runtime/sim/exact_predictor.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <vector>

#include "builder/swept/pair_plan.h"
#include "common/model/exact_check.h"
#include "ctab/ctab.h"
#include "runtime/dds/dds_env.h"

namespace ctab::sim {
namespace {

class ExactPredictor : public QueryBackend {
 public:
  explicit ExactPredictor(const CellConfig& config)
      : checker_(MakeExactChecker(config)), robots_(checker_.robot_count()), tcp_(3 * robots_) {
    latencies_.reserve(1 << 20);
  }

  void Run(MotionQuery* q, int n) override {
    for (int i = 0; i < n; ++i) {
      const int64_t t0 = dds::MonotonicNs();
      q[i].status = Decide(q[i].from, q[i].to, &q[i].pairs);
      latencies_.push_back(dds::MonotonicNs() - t0);
    }
  }

  std::string Describe() const override {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "by the exact predictor (exact model every %.1f mm of TCP travel; an idealised "
                  "reference, not rigorous between steps)",
                  kExactPredictorStep * 1000);
    return buf;
  }

 private:
  int Decide(const double* from, const double* to, uint64_t* pairs) {
    *pairs = 0;
    double travel = 0;
    for (int r = 0; r < robots_; ++r) {
      const double dx = to[3 * r] - from[3 * r], dy = to[3 * r + 1] - from[3 * r + 1],
                   dz = to[3 * r + 2] - from[3 * r + 2];
      travel = std::max(travel, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    if (!std::isfinite(travel)) return CTAB_E_INVALID;
    // A 1 m motion is 1000 samples; the sim's longest (its lookahead at
    // peak speed) are about a third of that.
    const int steps = std::max(1, static_cast<int>(std::ceil(travel / kExactPredictorStep)));
    uint64_t mask = 0;
    bool hit = false;  // also for pairs beyond the mask's 64 bits
    const int pair_count = static_cast<int>(checker_.pairs().size());
    for (int i = 0; i <= steps; ++i) {
      const double s = static_cast<double>(i) / steps;
      for (int j = 0; j < 3 * robots_; ++j) tcp_[j] = from[j] + (to[j] - from[j]) * s;
      if (i == steps) std::copy(to, to + 3 * robots_, tcp_.begin());
      if (hit && pair_count <= 64) {
        // After the first collision only the pairs not yet found need
        // checking (the answer and the mask are the same, sooner).
        if (std::popcount(mask) == pair_count) break;
        for (int k = 0; k < pair_count; ++k) {
          if (!(mask >> k & 1) && checker_.PairCollides(k, tcp_.data())) mask |= uint64_t{1} << k;
        }
        continue;
      }
      const ExactAnswer a = checker_.Check(tcp_.data());
      switch (a.kind) {
        case AnswerKind::kFree:
          break;
        case AnswerKind::kCollision:
          mask |= a.pair_mask;
          hit = true;
          break;
        case AnswerKind::kOutside:
          return CTAB_E_OUTSIDE;
        case AnswerKind::kInvalid:
          return CTAB_E_INVALID;
      }
    }
    *pairs = mask;
    return hit ? CTAB_COLLISION : CTAB_FREE;
  }

  ExactChecker checker_;
  int robots_;
  std::vector<double> tcp_;
};

}  // namespace

std::unique_ptr<QueryBackend> MakeExactPredictor(const CellConfig& config) {
  return std::unique_ptr<QueryBackend>(new ExactPredictor(config));
}

}  // namespace ctab::sim
