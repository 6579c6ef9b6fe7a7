// Builds on this machine cut into shards: one after another in this process,
// or handed out to worker processes (`ctab-build shard --serve`, each set up
// once for all its shards, process_pool.h) while this process joins their
// files in shard order as they arrive. The robot cells are computed once, by
// this process with every core the build owns, and handed to the workers in
// a checksummed file (robot_cells_file.h).
//
// Invariant: whatever the route, the shard count or the order the workers
// finish in, the merged content is that of BuildTable (build_api.h), byte
// for byte once written.
#ifndef CTAB_BUILDER_DISTRIBUTE_LOCAL_BUILD_H_
#define CTAB_BUILDER_DISTRIBUTE_LOCAL_BUILD_H_

#include <cstdint>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "common/format/table_content.h"
#include "common/model/cell.h"
#include "common/status.h"

namespace ctab {

// Default shards per worker process or MPI rank. Shards are cut by estimated
// work (shard_plan.h), and the estimate is rough (on two_delta_fine the second
// of 2 shards takes 1.7x the CPU of the first): handing out four per worker
// dynamically evens its errors out, while each shard's own cost (its file
// and parse in the parent) stays small. Finer defaults gained nothing
// measurable (docs/benchmarks.md).
inline constexpr uint32_t kShardsPerWorker = 4;

// The `shards` shards of the build, one after another in this process,
// sharing one computation of the robot cells, then merged. With `keep_dir`
// non-empty each shard file is also written there (the directory must
// exist). kInvalidArgument if shards < 1, kCancelled when `progress` says so.
// `progress` may be null.
Result<TableContent> BuildInProcessShards(const CellConfig& config, const BuildOptions& options,
                                          uint32_t shards, const std::string& keep_dir,
                                          ProgressSink* progress);

struct ProcessBuildOptions {
  std::string config_path;  // every worker loads the config from this file
  int processes = 2;        // P worker processes at most at once, >= 1
  uint32_t shards = 8;      // S >= 1, handed out one at a time
  // Where the robot cells and shard files go (kept); empty: a fresh
  // temporary directory, removed when the build ends.
  std::string keep_dir;
  // The workers' table flags (`--layout 4d ...`), so that they build
  // exactly `options.table`.
  std::vector<std::string> worker_flags;
};

// The build over worker processes: a dead worker's unfinished shard is
// recomputed (three attempts per shard), the shards it finished are kept;
// a worker's file that is corrupt or of another build is refused and its
// shard recomputed. The workers run this very binary (/proc/self/exe).
Result<TableContent> BuildInProcesses(const CellConfig& config, const BuildOptions& options,
                                      const ProcessBuildOptions& processes,
                                      ProgressSink* progress);

}  // namespace ctab

#endif  // CTAB_BUILDER_DISTRIBUTE_LOCAL_BUILD_H_
