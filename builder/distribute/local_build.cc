#include "builder/distribute/local_build.h"

#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "builder/distribute/process_pool.h"
#include "builder/sample/robot_cells_file.h"
#include "builder/shard/merge.h"
#include "builder/shard/shard_file.h"
#include "common/format/table_writer.h"

namespace ctab {
namespace {

// Attempts per shard: a shard survives two worker deaths; a third means
// something systematic (out of memory, a bug) that retrying will not fix.
constexpr int kMaxAttempts = 3;
// The robot cells in the work directory of `build --processes`.
constexpr char kRobotCellsFileName[] = "robot-cells.ctabcells";

std::string ShardName(ShardSpec s) {
  return "shard " + std::to_string(s.index) + "/" + std::to_string(s.count);
}

std::string ShardFileName(ShardSpec s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "shard-%05u-of-%05u.ctabshard", s.index, s.count);
  return buf;
}

// Shard-level progress of a sequence of shards in one process, mapped onto
// the whole build (shards are balanced by work, so each unseen shard is
// estimated at the size of the current one). `outer` may be null.
class ShardSequenceProgress final : public ProgressSink {
 public:
  ShardSequenceProgress(ProgressSink* outer, uint32_t count) : outer_(outer), count_(count) {}
  void SetTotal(uint64_t units) override {
    current_ = units;
    if (outer_) outer_->SetTotal(finished_ + units * (count_ - index_));
  }
  void Add(uint64_t units) override {
    if (outer_) outer_->Add(units);
  }
  bool Cancelled() const override { return outer_ != nullptr && outer_->Cancelled(); }
  void Mark(const std::string& event) override {
    if (outer_) outer_->Mark(event);
  }
  void NextShard() {
    finished_ += current_;
    current_ = 0;
    ++index_;
  }

 private:
  ProgressSink* const outer_;
  const uint32_t count_;
  uint32_t index_ = 0;
  uint64_t finished_ = 0;
  uint64_t current_ = 0;
};

// The work directory of a multi-process build: --keep-shards DIR, or a
// fresh temporary directory removed when this goes out of scope.
class WorkDir {
 public:
  ~WorkDir() {
    if (!temporary_ || path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  Status Init(const std::string& keep) {
    std::error_code ec;
    if (!keep.empty()) {
      std::filesystem::create_directories(keep, ec);
      if (ec) return Status::IoError(keep + ": cannot create directory: " + ec.message());
      path_ = keep;
      return Status::Ok();
    }
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ctab-build-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      return Status::IoError(pattern + ": cannot create temporary directory");
    }
    path_ = pattern;
    temporary_ = true;
    return Status::Ok();
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool temporary_ = false;
};

}  // namespace

Result<TableContent> BuildInProcessShards(const CellConfig& config, const BuildOptions& options,
                                          uint32_t shards, const std::string& keep_dir,
                                          ProgressSink* progress) {
  if (shards < 1) return Status::InvalidArgument("build: shards must be >= 1");
  ShardSequenceProgress sequence(progress, shards);
  const PreparedRobotCells cells = PrepareRobotCells(config, options.swept, options.threads);
  std::vector<std::string> files, names;
  for (uint32_t k = 0; k < shards; ++k) {
    const ShardSpec spec{k, shards};
    Result<std::string> bytes = ComputeShard(config, options, spec, cells, &sequence);
    if (!bytes.ok()) return bytes.status();
    sequence.NextShard();
    if (!keep_dir.empty()) {
      CTAB_RETURN_IF_ERROR(
          WriteFileAtomically(keep_dir + "/" + ShardFileName(spec), bytes.value()));
    }
    files.push_back(std::move(bytes).value());
    names.push_back(ShardName(spec));
  }
  return MergeShards(std::move(files), names, progress);
}

Result<TableContent> BuildInProcesses(const CellConfig& config, const BuildOptions& options,
                                      const ProcessBuildOptions& processes,
                                      ProgressSink* progress) {
  const uint32_t shards = processes.shards;
  if (processes.processes < 1 || shards < 1) {
    return Status::InvalidArgument("build: processes and shards must be >= 1");
  }
  WorkDir dir;
  CTAB_RETURN_IF_ERROR(dir.Init(processes.keep_dir));
  // The robot cells, once for every worker: computed here while the workers
  // are not yet running, so with all P * T cores the build owns (0 = all
  // cores), written next to the shards and freed before the workers start.
  const std::string cells_path = dir.path() + "/" + kRobotCellsFileName;
  {
    const int threads = options.threads > 0 ? options.threads * processes.processes : 0;
    if (progress) progress->Mark("parent: robot cells start");
    const PreparedRobotCells cells = PrepareRobotCells(config, options.swept, threads);
    if (progress) progress->Mark("parent: robot cells computed");
    CTAB_RETURN_IF_ERROR(WriteRobotCellsFile(cells, cells_path));
    if (progress) progress->Mark("parent: robot cells written");
  }
  if (progress != nullptr && progress->Cancelled()) return Status::Cancelled("build cancelled");
  const uint64_t config_hash = ConfigHash(config);
  const std::vector<std::string>& worker_flags = processes.worker_flags;
  ProcessPoolOptions pool;
  pool.max_running = processes.processes;
  pool.max_attempts = kMaxAttempts;
  pool.work_dir = dir.path();
  pool.progress = progress;
  pool.output_name = [shards](uint32_t k) { return ShardFileName({k, shards}); };
  pool.task_name = [shards](uint32_t k) { return ShardName({k, shards}); };
  // Persistent workers (process_pool.h, serve mode): each pays its set-up
  // (robot cells read, samplers, plan) once for all the shards it computes.
  pool.serve_argv = [&](int) {
    // /proc/self/exe: this very binary, even if the file was replaced or
    // deleted since it started (a rebuild during a long build).
    std::vector<std::string> argv = {"/proc/self/exe",
                                     "shard",
                                     processes.config_path,
                                     "--serve",
                                     std::to_string(shards),
                                     "--threads",
                                     std::to_string(options.threads),
                                     "--quiet",
                                     "--progress-fd",
                                     std::to_string(kWorkerProgressFd),
                                     "--robot-cells",
                                     cells_path};
    argv.insert(argv.end(), worker_flags.begin(), worker_flags.end());
    return argv;
  };
  // Each file is parsed as it arrives, once, and the files are concatenated
  // in shard order as soon as they can be (ShardConcatenator), while the
  // other workers still compute: the merge after the last one is shorter.
  std::vector<std::optional<ShardFile>> parsed(shards);
  std::optional<ShardFile> first;  // header and pair spaces of the first accepted
  std::optional<ShardConcatenator> concatenator;
  uint32_t next_to_append = 0;
  Status append_error;
  pool.keep_outputs = false;
  pool.check_output = [&](uint32_t k, const std::string& bytes) -> Status {
    // Cheap identity checks so that a bad file is recomputed now; the
    // merge's checks across the set follow (CheckSameBuild).
    Result<ShardFile> shard = ParseShard(bytes, ShardName({k, shards}));
    if (!shard.ok()) return shard.status();
    if (shard->shard_index != k || shard->shard_count != shards ||
        shard->config_hash != config_hash) {
      return Status::Mismatch("the file is shard " + std::to_string(shard->shard_index) + "/" +
                              std::to_string(shard->shard_count) + " of another build");
    }
    if (first) {
      CTAB_RETURN_IF_ERROR(CheckSameBuild(*shard, ShardName({k, shards}), *first,
                                          ShardName({first->shard_index, shards})));
    } else {
      first = *shard;
      for (ShardPair& p : first->pairs) p.nodes = NodeList(1);  // the header is enough
      concatenator.emplace(*first, progress);
    }
    parsed[k] = std::move(shard).value();
    // An overlap between shards is the builder's bug, not the worker's: no
    // retry would help; it fails the build after the pool.
    while (append_error.ok() && next_to_append < shards && parsed[next_to_append]) {
      append_error = concatenator->Append(&*parsed[next_to_append]);
      parsed[next_to_append].reset();
      ++next_to_append;
    }
    return Status::Ok();
  };
  Result<std::vector<std::string>> files = RunProcessPool(shards, pool);
  if (progress) progress->Mark("parent: pool done");
  if (!files.ok()) return files.status();  // else every shard is appended
  CTAB_RETURN_IF_ERROR(append_error);
  if (next_to_append != shards || !concatenator) {
    return Status::Internal("build: the pool returned before every shard was merged");
  }
  Result<TableContent> merged = std::move(*concatenator).Finish();
  if (progress) progress->Mark("parent: merged");
  return merged;
}


}  // namespace ctab
