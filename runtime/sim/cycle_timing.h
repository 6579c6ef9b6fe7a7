// What a paced control loop looked like from the wall clock: the period of
// every cycle (start to next start), split by whether the cycle was in the
// safe state, and how many cycles a lost service took to be reported.
//
// Periods go into 1 us bins up to kMaxBinUs (longer ones share the last
// bin; the maximum is kept exactly), allocated before the loop starts, so
// recording never allocates (or faults a page in) during a cycle.
#ifndef CTAB_RUNTIME_SIM_CYCLE_TIMING_H_
#define CTAB_RUNTIME_SIM_CYCLE_TIMING_H_

#include <algorithm>
#include <cstdint>
#include <vector>

namespace ctab::sim {

class PeriodHistogram {
 public:
  static constexpr int64_t kMaxBinUs = 20000;

  PeriodHistogram() : bins_(kMaxBinUs + 1, 0) {}
  void Add(int64_t period_ns) {
    const int64_t us = std::clamp<int64_t>(period_ns / 1000, 0, kMaxBinUs);
    ++bins_[static_cast<size_t>(us)];
    ++count_;
    max_ns_ = std::max(max_ns_, period_ns);
  }
  uint64_t count() const { return count_; }
  int64_t max_ns() const { return max_ns_; }
  // Cycles whose period exceeded limit_ns (to the bin: limit_ns / 1000 us).
  uint64_t Over(int64_t limit_ns) const {
    uint64_t n = 0;
    for (size_t us = static_cast<size_t>(limit_ns / 1000) + 1; us < bins_.size(); ++us) {
      n += bins_[us];
    }
    return n;
  }
  // The q-quantile in us (the lower edge of its bin, kMaxBinUs for any
  // longer period); 0 when empty.
  double QuantileUs(double q) const {
    if (count_ == 0) return 0;
    const uint64_t rank = static_cast<uint64_t>(q * static_cast<double>(count_ - 1));
    uint64_t seen = 0;
    for (size_t us = 0; us < bins_.size(); ++us) {
      seen += bins_[us];
      if (seen > rank) return static_cast<double>(us);
    }
    return static_cast<double>(kMaxBinUs);
  }

 private:
  std::vector<uint64_t> bins_;
  uint64_t count_ = 0;
  int64_t max_ns_ = 0;
};

struct CycleTiming {
  PeriodHistogram all;        // every cycle of a paced run
  PeriodHistogram safe;       // the cycles in the safe state
  // Lost-service reports: for each, the cycles from the first cycle with a
  // missed deadline of that spell to the cycle the service was reported
  // lost (1: in the same cycle). A service lost for want of a matched
  // server, with no miss before, counts 1.
  uint64_t detections = 0;
  uint64_t detect_cycles_max = 0;
};

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_CYCLE_TIMING_H_
