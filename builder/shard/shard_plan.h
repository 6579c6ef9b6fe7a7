// Stage 6a: cutting a build into blocks and shards.
//
// Each pair's key space is cut into the nodes of one block level: the
// highest level with at least kTargetBlocksPerPair nodes (level 0 if the
// space is smaller). That level depends only on the pair's space, never on
// the shard count, so shards and threads always compute the same blocks.
// Each block gets a deterministic work estimate: the number of its
// descendants `kEstimateDepth` levels down whose AABB blocks overlap
// (culling_pyramid.h), times their cells, plus one for the visit itself.
// Shards are contiguous runs of blocks (pair-major, Morton order within a
// pair) of about equal estimated work, not equal volume.
#ifndef CTAB_BUILDER_SHARD_SHARD_PLAN_H_
#define CTAB_BUILDER_SHARD_SHARD_PLAN_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/sample/sampler.h"

namespace ctab {

// 4096 blocks per pair let 64 shards of 64 blocks each balance within a few
// percent, and keep the per-block bookkeeping (a NodeList each) negligible.
inline constexpr uint64_t kTargetBlocksPerPair = 4096;
// Estimating one level below the block visits 2^(key dims) nodes per block
// at most (64 in 6D), each a few SATs: about 1 % of the sampling time on
// two_delta_fine (two levels cost 20 %), and fine enough to balance.
inline constexpr int kEstimateDepth = 1;

struct PlanBlock {
  uint32_t pair = 0;  // index into the build's pair list
  uint64_t code = 0;  // the block node's smallest code
  uint64_t weight = 0;
};

struct BuildPlan {
  std::vector<int> block_level;   // per pair
  std::vector<PlanBlock> blocks;  // pair-major, Morton order
  uint64_t total_weight = 0;
};

// The block level of a key space (see above).
int BlockLevel(const MortonSpace& key);

// Plans all pairs. Deterministic; `threads` only speeds the estimate.
BuildPlan PlanBuild(const std::vector<const PairSampler*>& pairs, int threads);

// Blocks [first, second) of shard `spec`. REQUIRES: spec.index < spec.count.
std::pair<size_t, size_t> ShardBlocks(const BuildPlan& plan, ShardSpec spec);

}  // namespace ctab

#endif  // CTAB_BUILDER_SHARD_SHARD_PLAN_H_
