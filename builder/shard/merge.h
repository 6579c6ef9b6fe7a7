// Stage 6c: merging a complete set of shard files into the table content.
// MergeShards (build_api.h) is implemented in merge.cc; this header exposes
// the step after validation for BuildTable and tests.
#ifndef CTAB_BUILDER_SHARD_MERGE_H_
#define CTAB_BUILDER_SHARD_MERGE_H_

#include <string>
#include <vector>

#include "builder/shard/shard_file.h"
#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

// Concatenates the shards' nodes per pair (in shard order), condenses
// across shard boundaries, assigns global payload ids, encodes the layout
// and fills the header. REQUIRES: `shards` parsed, mutually consistent and
// sorted by shard index (MergeShards checks all of this).
Result<TableContent> MergeParsedShards(std::vector<ShardFile> shards,
                                       ProgressSink* progress = nullptr);

// The checks MergeShards makes between two files of one set: `f` (named
// `f_name`) against `ref`: config hash, options fingerprint, shard count,
// robot pairs. kMismatch naming both and what differs.
Status CheckSameBuild(const ShardFile& f, const std::string& f_name, const ShardFile& ref,
                      const std::string& ref_name);

// MergeParsedShards one shard at a time, so that a caller receiving shards
// over time (`build --processes`) concatenates them while the last ones are
// still being computed; the result is MergeParsedShards' of the same set.
// REQUIRES: shards appended in index order 0, 1, ..., all of one build
// (CheckSameBuild against the first) and all of them before Finish.
class ShardConcatenator {
 public:
  // Takes the header fields and pair spaces of `head` (any shard of the set).
  // `progress` (may be null) receives the merge's phase marks.
  explicit ShardConcatenator(const ShardFile& head, ProgressSink* progress = nullptr);
  // Moves the shard's nodes into the merge (they are freed in *shard).
  // kCorrupt if a pair's nodes overlap those of the shard before it.
  Status Append(ShardFile* shard);
  // Condenses across shard boundaries, encodes the layout, fills the header.
  Result<TableContent> Finish() &&;

 private:
  TableContent out_;
  std::vector<PairSpace> spaces_;
  std::vector<NodeList> all_;  // per pair: the nodes so far
  ProgressSink* progress_ = nullptr;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_SHARD_MERGE_H_
