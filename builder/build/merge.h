// Stage 6c: merging a complete set of shard files into the table content.
// MergeShards (build_api.h) is implemented in merge.cc; this header exposes
// the step after validation for BuildTable and tests.
#ifndef CTAB_BUILDER_BUILD_MERGE_H_
#define CTAB_BUILDER_BUILD_MERGE_H_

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

}  // namespace ctab

#endif  // CTAB_BUILDER_BUILD_MERGE_H_
