// ComputeShard and BuildTable (build_api.h): the stages in order.
//   robot_cells (robot_cells_file.h; prepared once per build by callers
//   that compute several shards) -> ShardComputer (shard_computer.h: pair
//   spaces, samplers, plan; then the blocks of the shard) -> shard_file.
//   BuildTable = the one shard of a 1-shard build, then merge.
#include <omp.h>

#include <memory>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/shard/merge.h"
#include "builder/sample/robot_cells_file.h"
#include "builder/shard/shard_computer.h"
#include "builder/shard/shard_file.h"

namespace ctab {

namespace {

// Checks that do not need the robot cells, so that a bad request fails
// before the expensive stage.
Status CheckShardRequest(const BuildOptions& options, ShardSpec spec) {
  if (spec.count == 0 || spec.index >= spec.count) {
    return Status::InvalidArgument("shard " + std::to_string(spec.index) + "/" +
                                   std::to_string(spec.count) + ": need 0 <= K < S");
  }
  if (options.swept.subdivisions < 1) {
    return Status::InvalidArgument("swept subdivisions must be >= 1");
  }
  return Status::Ok();
}

}  // namespace

Result<std::string> ComputeShard(const CellConfig& config, const BuildOptions& options,
                                 ShardSpec spec, ProgressSink* progress) {
  CTAB_RETURN_IF_ERROR(CheckShardRequest(options, spec));
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const PreparedRobotCells cells = PrepareRobotCells(config, options.swept, threads);
  return ComputeShard(config, options, spec, cells, progress);
}

Result<std::string> ComputeShard(const CellConfig& config, const BuildOptions& options,
                                 ShardSpec spec, const PreparedRobotCells& prepared,
                                 ProgressSink* progress) {
  CTAB_RETURN_IF_ERROR(CheckShardRequest(options, spec));
  Result<std::unique_ptr<ShardComputer>> computer =
      ShardComputer::Create(config, options, prepared, progress);
  if (!computer.ok()) return computer.status();
  return computer.value()->Compute(spec, progress);
}

Result<TableContent> BuildTable(const CellConfig& config, const BuildOptions& options,
                                ProgressSink* progress) {
  CTAB_RETURN_IF_ERROR(CheckShardRequest(options, ShardSpec{0, 1}));
  Result<ShardFile> shard = Status::Internal("unset");
  {
    // The robot cells (and the samplers' pyramids) are gone before the merge.
    const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
    if (progress) progress->Mark("build: robot cells start");
    const PreparedRobotCells cells = PrepareRobotCells(config, options.swept, threads);
    if (progress) progress->Mark("build: robot cells computed");
    // BuildTable merges the ShardFile directly (ParseShard(SerializeShard(f))
    // is f, dictionary order included), which saves holding its bytes and a
    // parsed copy at the merge.
    Result<std::unique_ptr<ShardComputer>> computer = ShardComputer::Create(config, options, cells, progress);
    if (!computer.ok()) return computer.status();
    shard = computer.value()->ComputeFile(ShardSpec{0, 1}, progress);
  }
  if (progress) progress->Mark("build: samplers freed");
  if (!shard.ok()) return shard.status();
  std::vector<ShardFile> shards;
  shards.push_back(std::move(shard).value());
  Result<TableContent> merged = MergeParsedShards(std::move(shards), progress);
  if (progress) progress->Mark("build: merged");
  return merged;
}

}  // namespace ctab
