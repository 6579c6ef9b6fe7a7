// ShardComputer (shard_computer.h): the stages of a shard in order.
//   pair_space (+ symmetry decision) -> sampler per pair -> shard_plan, once;
//   then per shard: blocks of the shard, OpenMP dynamic over blocks ->
//   shard_file.
#include "builder/shard/shard_computer.h"

#include <omp.h>

#include <atomic>
#include <memory>
#include <string>
#include <utility>

#include "builder/sample/pair_space.h"
#include "builder/sample/robot_cells.h"
#include "builder/encode/symmetry.h"
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"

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

}  // namespace

Result<std::unique_ptr<ShardComputer>> ShardComputer::Create(const CellConfig& config,
                                                             const BuildOptions& options,
                                                             const PreparedRobotCells& prepared,
                                                             ProgressSink* progress) {
  if (options.swept.subdivisions < 1) {
    return Status::InvalidArgument("swept subdivisions must be >= 1");
  }
  const Layout layout = options.table.layout;
  Result<std::vector<int>> split = ResolveSplitAxes(layout, options.table.split);
  if (!split.ok()) return split.status();
  const uint32_t threshold = layout == Layout::k4D ? options.table.threshold : 0;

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

  std::unique_ptr<ShardComputer> c(new ShardComputer());
  c->threads_ = options.threads > 0 ? options.threads : omp_get_max_threads();
  c->cells_ = prepared.robots;
  ShardFile& h = c->header_;
  h.config_hash = ConfigHash(config);
  h.options_fingerprint = OptionsFingerprint(layout, *split, threshold, options.table.symmetry,
                                             options.swept, kBuilderVersion);
  h.cell = config.cell;
  h.builder_version = kBuilderVersion;
  h.grid = config.grid;
  h.layout = layout;
  h.threshold = threshold;
  h.symmetry = options.table.symmetry;
  h.subdivisions = static_cast<uint32_t>(options.swept.subdivisions);
  h.split = *split;
  for (const RobotConfig& r : config.robots) {
    h.robots.push_back({r.name, r.workspace.min, r.workspace.max});
  }
  c->spaces_.reserve(pairs.size());
  for (const RobotPair& p : pairs) {
    const bool fold = ShouldFold(config, p, options);
    c->spaces_.push_back(MakePairSpace(p.a, p.b, layout, *split, fold, config.grid));
  }
  // Samplers keep references to the spaces: take them after the vector is final.
  std::vector<const PairSampler*> views;
  for (size_t i = 0; i < pairs.size(); ++i) {
    c->samplers_.push_back(std::make_unique<PairSampler>(c->spaces_[i], *c->cells_[pairs[i].a],
                                                         *c->cells_[pairs[i].b]));
    views.push_back(c->samplers_.back().get());
  }
  if (progress) progress->Mark("compute: samplers ready");
  c->plan_ = PlanBuild(views, c->threads_);
  if (progress) progress->Mark("compute: planned");
  return c;
}

Result<ShardFile> ShardComputer::ComputeFile(ShardSpec spec, ProgressSink* progress) const {
  if (spec.count == 0 || spec.index >= spec.count) {
    return Status::InvalidArgument("shard " + std::to_string(spec.index) + "/" +
                                   std::to_string(spec.count) + ": need 0 <= K < S");
  }
  ShardFile shard = header_;
  shard.shard_index = spec.index;
  shard.shard_count = spec.count;
  for (const PairSpace& space : spaces_) {
    shard.pairs.push_back(ShardPair{space, NodeList(space.payload_words())});
  }

  const auto [first, last] = ShardBlocks(plan_, spec);
  if (progress) {
    uint64_t total = 0;
    for (size_t i = first; i < last; ++i) total += plan_.blocks[i].weight;
    progress->SetTotal(total);
  }

  // One output per block, concatenated in block order afterwards, so the
  // result does not depend on the thread count or schedule.
  std::vector<NodeList> outputs;
  outputs.reserve(last - first);
  for (size_t i = first; i < last; ++i) {
    outputs.emplace_back(spaces_[plan_.blocks[i].pair].payload_words());
  }
  std::atomic<bool> cancelled{false};
  const int64_t count = static_cast<int64_t>(last - first);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_)
  for (int64_t i = 0; i < count; ++i) {
    if (cancelled.load(std::memory_order_relaxed)) continue;
    if (progress && progress->Cancelled()) {
      cancelled.store(true);
      continue;
    }
    const PlanBlock& block = plan_.blocks[first + i];
    samplers_[block.pair]->SampleNode(block.code, plan_.block_level[block.pair], &outputs[i]);
    if (progress) progress->Add(block.weight);
  }
  if (cancelled.load()) return Status::Cancelled("build cancelled");
  if (progress) progress->Mark("compute: sampled");

  for (size_t i = 0; i < outputs.size(); ++i) {
    shard.pairs[plan_.blocks[first + i].pair].nodes.Append(outputs[i]);
    outputs[i] = NodeList(1);
  }
  if (progress) progress->Mark("compute: appended");
  return shard;
}

Result<std::string> ShardComputer::Compute(ShardSpec spec, ProgressSink* progress) const {
  Result<ShardFile> shard = ComputeFile(spec, progress);
  if (!shard.ok()) return shard.status();
  return SerializeShard(shard.value());
}

}  // namespace ctab
