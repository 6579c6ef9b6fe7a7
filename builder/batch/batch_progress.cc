// TableShare and TableWeight (batch_progress.h).
#include "builder/batch/batch_progress.h"

#include <algorithm>

#include "builder/swept/pair_plan.h"

namespace ctab {

uint64_t TableWeight(const CellConfig& config) {
  const uint64_t per_robot = uint64_t{config.grid[0]} * config.grid[1] * config.grid[2];
  const uint64_t pairs =
      config.pairs_auto ? MakeExactChecker(config).pairs().size() : config.pairs.size();
  return pairs * per_robot * per_robot;
}

void TableShare::ForwardLocked() {
  if (total_ == 0) return;
  // done / total of the weight, in 128 bits: weight x done can pass 2^64.
  const unsigned __int128 scaled =
      static_cast<unsigned __int128>(weight_) * std::min(done_, total_) / total_;
  const uint64_t target = static_cast<uint64_t>(scaled);
  if (target > sent_) {
    batch_->Add(target - sent_);
    sent_ = target;
  }
}

void TableShare::SetTotal(uint64_t units) {
  std::lock_guard<std::mutex> lock(mu_);
  total_ = units;
  ForwardLocked();
}

void TableShare::Add(uint64_t units) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ += units;
  ForwardLocked();
}

void TableShare::Complete() {
  std::lock_guard<std::mutex> lock(mu_);
  if (weight_ > sent_) batch_->Add(weight_ - sent_);
  sent_ = weight_;
}

}  // namespace ctab
