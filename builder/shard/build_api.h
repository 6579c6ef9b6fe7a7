// The build as the tools see it: options, shards, progress, merge.
//
// A build of a cell is cut into S shards by Morton prefix of each pair's key
// space (see shard_plan.h). ComputeShard() computes one shard into a
// self-describing shard file (bytes); MergeShards() checks a complete set of
// shard files and merges them into the table content. BuildTable() is both
// in one process. Whatever S, the thread count or the order shards are
// computed in, the merged content is the same, byte for byte once written.
#ifndef CTAB_BUILDER_SHARD_BUILD_API_H_
#define CTAB_BUILDER_SHARD_BUILD_API_H_

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "builder/swept/swept_bodies.h"
#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

struct BuildOptions {
  TableOptions table;  // layout, split axes, threshold, symmetry (config, then flags)
  int threads = 0;     // OpenMP threads; 0 = all cores
  SweptOptions swept;  // part of the table's meaning: recorded in shard files
};

struct ShardSpec {
  uint32_t index = 0;  // K in [0, count)
  uint32_t count = 1;  // S >= 1
};

// Receives progress from a running build; implementations must be
// thread-safe (Add is called from worker threads).
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void SetTotal(uint64_t units) = 0;  // work units of this shard
  virtual void Add(uint64_t units) = 0;
  // Polled by the build; when true the build stops soon with kCancelled.
  virtual bool Cancelled() const = 0;
  // A phase of the build ended ("merge: condensed"): for measuring where the
  // wall time goes. Called from one thread at a time; ignored by default.
  virtual void Mark(const std::string& event) {}
};

// Computes shard `spec` of the build. REQUIRES: config validated.
// Returns the shard file bytes (shard_file.h), or kCancelled.
Result<std::string> ComputeShard(const CellConfig& config, const BuildOptions& options,
                                 ShardSpec spec, ProgressSink* progress = nullptr);

// The same from robot cells prepared once for the whole build
// (robot_cells_file.h: PrepareRobotCells, or read from the file another
// process wrote), so that S shards do not compute them S times; the bytes
// are those of the call above. kMismatch when `cells` were prepared for
// another config, grid or swept options (CheckRobotCellsFor).
struct PreparedRobotCells;
Result<std::string> ComputeShard(const CellConfig& config, const BuildOptions& options,
                                 ShardSpec spec, const PreparedRobotCells& cells,
                                 ProgressSink* progress = nullptr);

// Merges shard files (their bytes; `names` label them in messages). Refuses
// a missing, duplicate, foreign (other config or options) or corrupt shard
// with a clear error. `progress` (may be null) receives the phase marks.
Result<TableContent> MergeShards(const std::vector<std::string>& shard_files,
                                 const std::vector<std::string>& names,
                                 ProgressSink* progress = nullptr);
// The same, consuming the files: each file's bytes are freed as soon as it
// is parsed, so that the merge does not hold the shards twice.
Result<TableContent> MergeShards(std::vector<std::string>&& shard_files,
                                 const std::vector<std::string>& names,
                                 ProgressSink* progress = nullptr);

// All shards in this process, then merge. Fills header fields (names,
// workspaces, hash, version); build_time_unix is set by the caller.
Result<TableContent> BuildTable(const CellConfig& config, const BuildOptions& options,
                                ProgressSink* progress = nullptr);

}  // namespace ctab

#endif  // CTAB_BUILDER_SHARD_BUILD_API_H_
