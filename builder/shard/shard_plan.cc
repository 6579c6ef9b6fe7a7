#include "builder/shard/shard_plan.h"

#include <omp.h>

#include <algorithm>

namespace ctab {

int BlockLevel(const MortonSpace& key) {
  int level = 0;
  for (int l = key.max_level(); l >= 0; --l) {
    const int bits = key.total_bits() - key.span_bits(l);
    if ((uint64_t{1} << bits) >= kTargetBlocksPerPair) {
      level = l;
      break;
    }
  }
  return level;
}

BuildPlan PlanBuild(const std::vector<const PairSampler*>& pairs, int threads) {
  BuildPlan plan;
  const int t = threads > 0 ? threads : omp_get_max_threads();
  for (uint32_t p = 0; p < pairs.size(); ++p) {
    const PairSampler& sampler = *pairs[p];
    const MortonSpace& key = sampler.space().key;
    const int level = BlockLevel(key);
    plan.block_level.push_back(level);
    const int est = std::max(level - kEstimateDepth, 0);
    const int64_t count = int64_t{1} << (key.total_bits() - key.span_bits(level));
    const uint64_t per_block = uint64_t{1} << (key.span_bits(level) - key.span_bits(est));
    const uint64_t est_cells = uint64_t{1} << key.span_bits(est);
    const size_t start = plan.blocks.size();
    plan.blocks.resize(start + count);
#pragma omp parallel for schedule(dynamic, 16) num_threads(t)
    for (int64_t b = 0; b < count; ++b) {
      const uint64_t code = static_cast<uint64_t>(b) << key.span_bits(level);
      uint64_t w = 1;
      if (sampler.NodeMayCollide(code, level)) {
        for (uint64_t d = 0; d < per_block; ++d) {
          const uint64_t sub = code + (d << key.span_bits(est));
          if (sampler.NodeMayCollide(sub, est)) w += est_cells;
        }
      }
      plan.blocks[start + b] = {p, code, w};
    }
  }
  for (const PlanBlock& b : plan.blocks) plan.total_weight += b.weight;
  return plan;
}

std::pair<size_t, size_t> ShardBlocks(const BuildPlan& plan, ShardSpec spec) {
  // Block i goes to shard floor(before(i) * S / total), where before(i) is
  // the weight of the blocks ahead of it: monotone in i, so runs are
  // contiguous, and each shard's share is within one block of total / S.
  size_t first = plan.blocks.size(), last = plan.blocks.size();
  bool found = false;
  unsigned __int128 before = 0;
  for (size_t i = 0; i < plan.blocks.size(); ++i) {
    const uint64_t shard = static_cast<uint64_t>(
        before * spec.count / std::max<uint64_t>(plan.total_weight, 1));
    if (shard == spec.index && !found) {
      first = i;
      found = true;
    }
    if (shard > spec.index) {
      last = i;
      break;
    }
    before += plan.blocks[i].weight;
  }
  if (!found) return {plan.blocks.size(), plan.blocks.size()};
  return {first, last};
}

}  // namespace ctab
