// One progress display for a whole batch: each table's build reports to a
// TableShare, which turns the build's own work units into that table's
// share of the batch, measured in 6D cells (the table's weight). The
// display thus shows one bar, one rate and one ETA over every table.
//
// Invariant: a share never reports more than its weight, and reports all
// of it exactly once the table is done (Complete), so the batch's done
// count is the weights of finished tables plus the finished fraction of
// the running one, however often a build re-estimates its total.
#ifndef CTAB_BUILDER_BATCH_BATCH_PROGRESS_H_
#define CTAB_BUILDER_BATCH_BATCH_PROGRESS_H_

#include <cstdint>
#include <mutex>
#include <string>

#include "builder/shard/build_api.h"
#include "common/model/cell.h"

namespace ctab {

// 6D cells a table of `config` covers: pairs x (cells per robot)^2, the
// pairs counted as the exact model counts them (pairs: auto proved).
uint64_t TableWeight(const CellConfig& config);

class TableShare final : public ProgressSink {
 public:
  // `batch` receives Add() in weight units; it outlives this share.
  TableShare(ProgressSink* batch, uint64_t weight) : batch_(batch), weight_(weight) {}

  void SetTotal(uint64_t units) override;
  void Add(uint64_t units) override;
  bool Cancelled() const override { return batch_->Cancelled(); }
  void Mark(const std::string& event) override { batch_->Mark(event); }

  // The table is written: whatever the build reported, all of its weight.
  void Complete();

 private:
  void ForwardLocked();

  ProgressSink* const batch_;
  const uint64_t weight_;
  std::mutex mu_;  // Add comes from the build's worker threads
  uint64_t total_ = 0, done_ = 0, sent_ = 0;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_BATCH_PROGRESS_H_
