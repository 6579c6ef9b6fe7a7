// Stage 6c: merging a complete set of shard files into the table content.
// MergeShards (build_api.h) is implemented in merge.cc; this header exposes
// the step after validation for BuildTable and tests.
#ifndef CTAB_BUILDER_BUILD_MERGE_H_
#define CTAB_BUILDER_BUILD_MERGE_H_

#include <string>
#include <vector>

#include "builder/build/shard_file.h"
#include "common/status.h"
#include "common/table_content.h"

namespace ctab {

// Concatenates the shards' nodes per pair (in shard order), condenses
// across shard boundaries, assigns global payload ids, encodes the layout
// and fills the header. REQUIRES: `shards` parsed, mutually consistent and
// sorted by shard index (MergeShards checks all of this).
Result<TableContent> MergeParsedShards(std::vector<ShardFile> shards);

// MergeShards (build_api.h) of shard files parsed already (ParseShard), in
// any order: the same checks (foreign, duplicate, missing) and the same
// merge. For `build --processes`, which parses each file as it arrives
// (to recompute a bad one at once) and so need not parse it twice.
Result<TableContent> MergeShardFiles(std::vector<ShardFile>&& shards,
                                     const std::vector<std::string>& names);

}  // namespace ctab

#endif  // CTAB_BUILDER_BUILD_MERGE_H_
