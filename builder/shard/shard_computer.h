// The shard-independent set-up of a build, made once, and the shards computed
// from it.
//
// Computing a shard has a fixed part that does not depend on which shard:
// the robot pairs, the check of the prepared robot cells, the samplers (their
// culling pyramids) and the build plan (shard_plan.h: its block levels,
// blocks and work estimates). ShardComputer makes that part once, so that a
// process computing several shards (`ctab-build shard --serve`, the
// persistent workers of `build --processes`; BuildTable's one shard) pays it
// once. Compute(spec) gives exactly the bytes ComputeShard (build_api.h)
// gives for `spec`: ComputeShard is built on it.
//
// Ownership: keeps shared references to the robot cells of `prepared` (they
// live as long as this object) and copies of the config data it needs; the
// config and options passed to Create need not outlive it.
// Thread safety: Compute may be called from one thread at a time (it runs
// its own OpenMP team of options.threads threads); the object is otherwise
// immutable after Create.
#ifndef CTAB_BUILDER_SHARD_SHARD_COMPUTER_H_
#define CTAB_BUILDER_SHARD_SHARD_COMPUTER_H_

#include <memory>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/sample/robot_cells_file.h"
#include "builder/sample/sampler.h"
#include "builder/shard/shard_file.h"
#include "builder/shard/shard_plan.h"
#include "builder/config/cell_config.h"
#include "common/status.h"

namespace ctab {

class ShardComputer {
 public:
  // Plans the build of `config` from `prepared`. REQUIRES: config validated.
  // Errors: kInvalidArgument (bad swept options or split axes), kMismatch
  // (robot cells of another build, CheckRobotCellsFor).
  static Result<std::unique_ptr<ShardComputer>> Create(const CellConfig& config,
                                                       const BuildOptions& options,
                                                       const PreparedRobotCells& prepared,
                                                       ProgressSink* progress = nullptr);

  // Shard `spec` as a parsed shard file (what ParseShard of Compute's bytes
  // gives). kInvalidArgument for a bad spec, kCancelled when
  // progress->Cancelled() during the sampling.
  Result<ShardFile> ComputeFile(ShardSpec spec, ProgressSink* progress = nullptr) const;

  // The same, serialised (SerializeShard).
  Result<std::string> Compute(ShardSpec spec, ProgressSink* progress = nullptr) const;

  ShardComputer(const ShardComputer&) = delete;
  ShardComputer& operator=(const ShardComputer&) = delete;

 private:
  ShardComputer() = default;

  int threads_ = 1;
  ShardFile header_;  // every field but the pairs' nodes (they stay empty)
  // The robot cells the samplers read, kept alive here.
  std::vector<std::shared_ptr<const RobotCells>> cells_;
  // The spaces the samplers reference (a vector that never changes size).
  std::vector<PairSpace> spaces_;
  std::vector<std::unique_ptr<PairSampler>> samplers_;
  BuildPlan plan_;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_SHARD_SHARD_COMPUTER_H_
