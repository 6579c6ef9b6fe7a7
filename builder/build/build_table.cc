// ComputeShard and BuildTable (build_api.h): the stages in order.
//   robot_cells (robot_cells_file.h; prepared once per build by callers
//   that compute several shards) -> pair_space (+ symmetry decision) ->
//   sampler per pair -> shard_plan -> blocks of this shard, OpenMP dynamic
//   over blocks -> shard_file. BuildTable = every shard of a 1-shard build, then merge.
#include <omp.h>

#include <atomic>
#include <memory>
#include <string>

#include "builder/build/build_api.h"
#include "builder/build/merge.h"
#include "builder/build/pair_space.h"
#include "builder/build/robot_cells.h"
#include "builder/build/robot_cells_file.h"
#include "builder/build/sampler.h"
#include "builder/build/shard_file.h"
#include "builder/build/shard_plan.h"
#include "builder/build/symmetry.h"
#include "builder/model/exact_check.h"

#ifndef CTAB_VERSION_STRING
#error "CTAB_VERSION_STRING must be defined by the build (CMakeLists.txt)"
#endif

namespace ctab {

namespace {

const std::string kBuilderVersion = std::string("ctab ") + CTAB_VERSION_STRING;

// Whether pair (a, b) is stored folded: `symmetry: off` never folds,
// `auto` folds when symmetry.h proves the reflection sound.
bool ShouldFold(const CellConfig& config, RobotPair pair, const BuildOptions& options) {
  if (options.table.symmetry == SymmetryMode::kOff) return false;
  return DecideFold(config, pair.a, pair.b).fold;
}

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

namespace {

// ComputeShard before serialisation: BuildTable merges the ShardFile
// directly (ParseShard(SerializeShard(f)) is f, dictionary order included),
// which saves holding its bytes and a parsed copy at the merge.
Result<ShardFile> ComputeShardFile(const CellConfig& config, const BuildOptions& options,
                                   ShardSpec spec, const PreparedRobotCells& prepared,
                                   ProgressSink* progress) {
  CTAB_RETURN_IF_ERROR(CheckShardRequest(options, spec));
  const Layout layout = options.table.layout;
  Result<std::vector<int>> split = ResolveSplitAxes(layout, options.table.split);
  if (!split.ok()) return split.status();
  const uint32_t threshold = layout == Layout::k4D ? options.table.threshold : 0;
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();

  std::vector<DeltaRobot> robots;
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  const std::vector<RobotPair> pairs = PlanPairs(config, robots);
  {
    std::vector<int> needed, body_counts;
    for (const RobotPair& p : pairs) {
      needed.push_back(p.a);
      needed.push_back(p.b);
    }
    for (const DeltaRobot& r : robots) body_counts.push_back(r.body_count());
    CTAB_RETURN_IF_ERROR(
        CheckRobotCellsFor(prepared, config, options.swept, needed, body_counts, "robot cells"));
  }
  const std::vector<std::shared_ptr<const RobotCells>>& cells = prepared.robots;

  ShardFile shard;
  shard.config_hash = ConfigHash(config);
  shard.options_fingerprint = OptionsFingerprint(layout, *split, threshold, options.table.symmetry,
                                                 options.swept, kBuilderVersion);
  shard.shard_index = spec.index;
  shard.shard_count = spec.count;
  shard.cell = config.cell;
  shard.builder_version = kBuilderVersion;
  shard.grid = config.grid;
  shard.layout = layout;
  shard.threshold = threshold;
  shard.symmetry = options.table.symmetry;
  shard.subdivisions = static_cast<uint32_t>(options.swept.subdivisions);
  shard.split = *split;
  for (const RobotConfig& r : config.robots) {
    shard.robots.push_back({r.name, r.workspace.min, r.workspace.max});
  }

  std::vector<std::unique_ptr<PairSampler>> samplers;
  std::vector<const PairSampler*> views;
  for (const RobotPair& p : pairs) {
    const bool fold = ShouldFold(config, p, options);
    ShardPair sp{MakePairSpace(p.a, p.b, layout, *split, fold, config.grid), NodeList(1)};
    sp.nodes = NodeList(sp.space.payload_words());
    shard.pairs.push_back(std::move(sp));
  }
  // Samplers keep references to the spaces: take them after the vector is final.
  for (size_t i = 0; i < pairs.size(); ++i) {
    samplers.push_back(std::make_unique<PairSampler>(shard.pairs[i].space, *cells[pairs[i].a],
                                                     *cells[pairs[i].b]));
    views.push_back(samplers.back().get());
  }

  const BuildPlan plan = PlanBuild(views, threads);
  const auto [first, last] = ShardBlocks(plan, spec);
  if (progress) {
    uint64_t total = 0;
    for (size_t i = first; i < last; ++i) total += plan.blocks[i].weight;
    progress->SetTotal(total);
  }

  // One output per block, concatenated in block order afterwards, so the
  // result does not depend on the thread count or schedule.
  std::vector<NodeList> outputs;
  outputs.reserve(last - first);
  for (size_t i = first; i < last; ++i) {
    outputs.emplace_back(shard.pairs[plan.blocks[i].pair].space.payload_words());
  }
  std::atomic<bool> cancelled{false};
  const int64_t count = static_cast<int64_t>(last - first);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int64_t i = 0; i < count; ++i) {
    if (cancelled.load(std::memory_order_relaxed)) continue;
    if (progress && progress->Cancelled()) {
      cancelled.store(true);
      continue;
    }
    const PlanBlock& block = plan.blocks[first + i];
    samplers[block.pair]->SampleNode(block.code, plan.block_level[block.pair], &outputs[i]);
    if (progress) progress->Add(block.weight);
  }
  if (cancelled.load()) return Status::Cancelled("build cancelled");

  for (size_t i = 0; i < outputs.size(); ++i) {
    shard.pairs[plan.blocks[first + i].pair].nodes.Append(outputs[i]);
    outputs[i] = NodeList(1);
  }
  return shard;
}

}  // namespace

Result<std::string> ComputeShard(const CellConfig& config, const BuildOptions& options,
                                 ShardSpec spec, const PreparedRobotCells& prepared,
                                 ProgressSink* progress) {
  Result<ShardFile> shard = ComputeShardFile(config, options, spec, prepared, progress);
  if (!shard.ok()) return shard.status();
  return SerializeShard(shard.value());
}

Result<TableContent> BuildTable(const CellConfig& config, const BuildOptions& options,
                                ProgressSink* progress) {
  CTAB_RETURN_IF_ERROR(CheckShardRequest(options, ShardSpec{0, 1}));
  Result<ShardFile> shard = Status::Internal("unset");
  {
    // The robot cells (and the samplers' pyramids) are gone before the merge.
    const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
    const PreparedRobotCells cells = PrepareRobotCells(config, options.swept, threads);
    shard = ComputeShardFile(config, options, ShardSpec{0, 1}, cells, progress);
  }
  if (!shard.ok()) return shard.status();
  std::vector<ShardFile> shards;
  shards.push_back(std::move(shard).value());
  return MergeParsedShards(std::move(shards));
}

}  // namespace ctab
