// ctab-build build: config in, table out; in this process, in P worker
// processes on this machine, or over MPI ranks.
//
//   P = 1, no --shards: BuildTable in process (threads only).
//   P = 1, --shards S:  the S shards one after another in process, merged.
//   P > 1:              S shards handed out to P persistent worker
//                       processes (`ctab-build shard --serve`, each set up
//                       once for all its shards, process_pool.h); the robot
//                       cells are computed once here, with P * T threads,
//                       and handed to the workers in a file
//                       (robot_cells_file.h).
//   --mpi:              under mpirun, shards over the ranks (mpi_build.h).
// In-process shards share one computation of the robot cells too.
// Whatever the route, the table has the same bytes.
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "builder/build/build_api.h"
#include "builder/build/merge.h"
#include "builder/build/process_pool.h"
#include "builder/build/progress.h"
#include "builder/build/robot_cells_file.h"
#include "builder/build/shard_file.h"
#include "builder/build/table_writer.h"
#include "builder/config/cell_config.h"
#include "builder/model/exact_check.h"
#include "builder/tools/build_flags.h"
#include "builder/tools/commands.h"

#ifdef CTAB_WITH_MPI
#include <mpi.h>

#include "builder/build/mpi_build.h"
#endif

namespace ctab {
namespace {

// Default shards per worker process or rank: four. Shards are cut by
// estimated work (shard_plan.h), but the estimate is rough: on
// two_delta_fine the second of 2 shards takes 1.7x the CPU of the first.
// With the robot cells shared (robot_cells_file.h) a shard's own set-up is
// small (alone: 0.08 s CPU, most of it reading the robot cells, against
// 2.2 s when it computes them), so more shards, handed out dynamically,
// even the estimate's errors out. Measured 2026-12-14 (HEAD 50f8d62), each
// shard of two_delta_fine alone on one thread (user+sys s; their sum; the
// makespan of the pool's in-order dynamic hand-out on 2 workers):
//   S = 2:  2.03 3.51                                  sum 5.54  makespan 3.51
//   S = 4:  1.11 1.00 2.28 1.36                        sum 5.75  makespan 3.28
//   S = 6:  0.71 0.98 0.48 1.68 1.20 0.82              sum 5.87  makespan 3.21
//   S = 8:  0.56 0.64 0.60 0.49 1.28 1.09 0.71 0.72    sum 6.09  makespan 3.17
//   S = 16: sum 6.62, makespan 3.56 (a big shard drew late)
// 4 per worker is the shortest; beyond it the per-shard set-up and the luck
// of the order outweigh the finer grain. (Before the robot cells were
// shared, each shard recomputed them and one per worker was best.)
// Since the workers are persistent (shard --serve), the set-up is paid once
// per worker, not per shard; a shard's own cost is its serialisation, file
// and parse in the parent (about 0.01 s each on two_delta_fine), and the
// 8 shards of 2 workers ended within 0.04 s of each other (CTAB_BUILD_TIMELINE,
// 2026-12-14). Finer defaults (16, 24) were tried but the machine was too
// loaded to rank them: 4 per worker stays until measured on a quiet machine.
constexpr uint32_t kShardsPerWorker = 4;
// Attempts per shard: a shard survives two worker deaths; a third means
// something systematic (out of memory, a bug) that retrying will not fix.
constexpr int kMaxAttempts = 3;
// The robot cells in the work directory of `build --processes`.
constexpr char kRobotCellsFileName[] = "robot-cells.ctabcells";
// Worker processes on one machine: beyond any machine we target.
constexpr int64_t kMaxProcesses = 1024;

struct BuildArgs {
  std::string config_path;
  std::string output;
  int processes = 1;
  int threads = -1;     // -1: not given
  uint32_t shards = 0;  // 0: not given
  bool mpi = false;
  bool quiet = false;
  std::string keep_shards;  // directory, or empty
  TableFlags table_flags;
};

void PrintBuildUsage(FILE* out) {
  std::fprintf(
      out,
      "usage: ctab-build build CONFIG -o TABLE [options]\n"
      "       mpirun -np N ctab-build build CONFIG -o TABLE --mpi [options]\n\n"
      "Builds the collision table of CONFIG. The table's bytes do not depend on how\n"
      "it was built (processes, threads, shards, ranks).\n\n"
      "options:\n"
      "  -o, --output TABLE    the table file to write (atomically)\n"
      "  --processes P         worker processes on this machine (default 1: in process)\n"
      "  --threads T           OpenMP threads per process (default: all cores for P = 1,\n"
      "                        else cores / P, at least 1)\n"
      "  --shards S            shards to cut the build into (default: 4 per process or\n"
      "                        worker rank)\n"
      "  --mpi                 run under mpirun: rank 0 hands out shards and writes the table\n"
      "%s"
      "  --keep-shards DIR     keep the shard files in DIR (created if missing); with\n"
      "                        --processes also the robot cells (robot-cells.ctabcells,\n"
      "                        for `ctab-build shard --robot-cells`)\n"
      "  --quiet               no progress on stderr\n\n"
      "Progress: a bar on a terminal, plain lines otherwise, after the first second.\n"
      "Ctrl-C stops the build (exit 130) and writes no table; a second Ctrl-C quits at once.\n"
      "The table records the build time: $SOURCE_DATE_EPOCH if set, else now.\n",
      kTableFlagsHelp);
}

// Returns 0 to go on, else the exit code (help printed, or usage error).
int ParseBuildArgs(int argc, char** argv, BuildArgs* a) {
  FlagCursor args(argc, argv);
  Status error;
  while (!args.Done() && error.ok()) {
    const std::string flag = args.Next();
    if (flag == "--help" || flag == "-h") {
      PrintBuildUsage(stdout);
      return -1;
    }
    Result<bool> table_flag = ConsumeTableFlag(flag, &args, &a->table_flags);
    if (!table_flag.ok()) {
      error = table_flag.status();
    } else if (table_flag.value()) {
      continue;
    } else if (flag == "-o" || flag == "--output") {
      args.StringInto(&a->output, &error);
    } else if (flag == "--processes") {
      args.IntInto(1, kMaxProcesses, &a->processes, &error);
    } else if (flag == "--threads") {
      args.IntInto(0, kMaxThreads, &a->threads, &error);
    } else if (flag == "--shards") {
      args.IntInto(1, kMaxShards, &a->shards, &error);
    } else if (flag == "--keep-shards") {
      args.StringInto(&a->keep_shards, &error);
    } else if (flag == "--mpi") {
      a->mpi = true;
    } else if (flag == "--quiet" || flag == "-q") {
      a->quiet = true;
    } else if (!flag.empty() && flag[0] == '-') {
      error = Status::InvalidArgument("unknown option '" + flag + "'");
    } else if (a->config_path.empty()) {
      a->config_path = flag;
    } else {
      error = Status::InvalidArgument("unexpected argument '" + flag + "'");
    }
  }
  if (error.ok() && a->config_path.empty()) error = Status::InvalidArgument("missing CONFIG");
  if (error.ok() && a->output.empty()) error = Status::InvalidArgument("missing -o TABLE");
  if (error.ok() && a->mpi && a->processes > 1) {
    error = Status::InvalidArgument("--mpi and --processes exclude each other (use mpirun -np)");
  }
  if (!error.ok()) {
    std::fprintf(stderr, "ctab-build build: %s\n\n", error.message().c_str());
    PrintBuildUsage(stderr);
    return 2;
  }
  return 0;
}

// 6D cells the build covers, for the cells/s figure; 0 when unknown (pairs:
// auto with three or more robots: which pairs interact is found later).
double CellsOfBuild(const CellConfig& config) {
  const double per_robot = static_cast<double>(config.grid[0]) * config.grid[1] * config.grid[2];
  double pairs = 0;
  if (!config.pairs_auto) {
    pairs = static_cast<double>(config.pairs.size());
  } else if (config.robots.size() == 2) {
    pairs = 1;  // at most one pair; if it cannot meet, the build is instant
  }
  return pairs * per_robot * per_robot;
}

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
// estimated at the size of the current one).
class ShardSequenceProgress final : public ProgressSink {
 public:
  ShardSequenceProgress(ProgressSink* outer, uint32_t count) : outer_(outer), count_(count) {}
  void SetTotal(uint64_t units) override {
    current_ = units;
    outer_->SetTotal(finished_ + units * (count_ - index_));
  }
  void Add(uint64_t units) override { outer_->Add(units); }
  bool Cancelled() const override { return outer_->Cancelled(); }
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

Result<TableContent> BuildInProcessShards(const CellConfig& config, const BuildOptions& options,
                                          uint32_t shards, const std::string& keep_dir,
                                          ProgressSink* progress) {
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
  return MergeShards(std::move(files), names);
}

Result<TableContent> BuildInProcesses(const BuildArgs& args, const CellConfig& config,
                                      const BuildOptions& options, uint32_t shards,
                                      ProgressSink* progress) {
  WorkDir dir;
  CTAB_RETURN_IF_ERROR(dir.Init(args.keep_shards));
  // The robot cells, once for every worker: computed here while the workers
  // are not yet running, so with all P * T cores the build owns (0 = all
  // cores), written next to the shards and freed before the workers start.
  const std::string cells_path = dir.path() + "/" + kRobotCellsFileName;
  {
    const int threads = options.threads > 0 ? options.threads * args.processes : 0;
    TimelineMark("parent: robot cells start");
    const PreparedRobotCells cells = PrepareRobotCells(config, options.swept, threads);
    TimelineMark("parent: robot cells computed");
    CTAB_RETURN_IF_ERROR(WriteRobotCellsFile(cells, cells_path));
    TimelineMark("parent: robot cells written");
  }
  if (progress != nullptr && progress->Cancelled()) return Status::Cancelled("build cancelled");
  const uint64_t config_hash = ConfigHash(config);
  std::vector<std::string> worker_flags = TableOptionsToArgs(options.table);
  ProcessPoolOptions pool;
  pool.max_running = args.processes;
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
                                     args.config_path,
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
      concatenator.emplace(*first);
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
  TimelineMark("parent: pool done");
  if (!files.ok()) return files.status();  // else every shard is appended
  CTAB_RETURN_IF_ERROR(append_error);
  if (next_to_append != shards || !concatenator) {
    return Status::Internal("build: the pool returned before every shard was merged");
  }
  Result<TableContent> merged = std::move(*concatenator).Finish();
  TimelineMark("parent: merged");
  return merged;
}

// Reports the end of a build and writes the table; returns the exit code.
int FinishBuild(Result<TableContent> table, const std::string& output, ConsoleProgress* progress) {
  if (table.ok()) {
    Result<int64_t> when = BuildTimeUnix();
    Status written = when.ok() ? Status::Ok() : when.status();
    if (written.ok()) {
      table->build_time_unix = when.value();
      written = WriteTable(table.value(), output);
      TimelineMark("table written");
    }
    progress->Finish(written.ok());
    if (!written.ok()) {
      std::fprintf(stderr, "ctab-build build: %s\n", written.ToString().c_str());
      return 1;
    }
    return 0;
  }
  progress->Finish(false);
  if (table.status().code() == StatusCode::kCancelled || InterruptRequested()) {
    std::fprintf(stderr, "ctab-build build: cancelled; no table written\n");
    return kInterruptedExitCode;
  }
  std::fprintf(stderr, "ctab-build build: %s\n", table.status().ToString().c_str());
  return 1;
}

Result<BuildOptions> ResolveOptions(const CellConfig& config, const BuildArgs& args, int workers) {
  Result<TableOptions> table = ApplyTableFlags(config.table, args.table_flags);
  if (!table.ok()) return table.status();
  if (config.pairs_auto && ExactChecker(config).pairs().empty()) {
    // A table holds 1..64 pairs (schemas/table_format.md): say why there
    // is none rather than fail in the writer.
    return Status::InvalidArgument(
        "cell '" + config.cell + "': no two robots can ever collide (pairs: auto found no pair "
        "whose reach envelopes meet), so there is nothing to store; list a pair under "
        "'pairs:' to build a table that answers free inside the workspaces");
  }
  BuildOptions options;
  options.table = table.value();
  if (args.threads >= 0) {
    options.threads = args.threads;
  } else if (workers > 1) {
    // Share the cores among the workers rather than oversubscribe them.
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    options.threads = std::max(1, cores / workers);
  }
  return options;
}

int RunLocalBuild(const BuildArgs& args) {
  TimelineMark("build start");
  Result<CellConfig> config = LoadCellConfig(args.config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "ctab-build build: %s\n", config.status().message().c_str());
    return 1;
  }
  Result<BuildOptions> options = ResolveOptions(config.value(), args, args.processes);
  if (!options.ok()) {
    std::fprintf(stderr, "ctab-build build: %s\n", options.status().message().c_str());
    return 2;
  }
  InstallInterruptHandler(!args.quiet);
  ConsoleProgress progress(ProgressOptions{
      .quiet = args.quiet, .label = "build", .cells_total = CellsOfBuild(config.value())});
  if (args.processes > 1) {
    const uint32_t shards = args.shards > 0 ? args.shards : kShardsPerWorker * args.processes;
    return FinishBuild(BuildInProcesses(args, config.value(), options.value(), shards, &progress),
                       args.output, &progress);
  }
  if (args.shards > 0 || !args.keep_shards.empty()) {
    const uint32_t shards = std::max<uint32_t>(1, args.shards);
    if (!args.keep_shards.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(args.keep_shards, ec);
      if (ec) {
        std::fprintf(stderr, "ctab-build build: %s: cannot create directory: %s\n",
                     args.keep_shards.c_str(), ec.message().c_str());
        return 1;
      }
    }
    return FinishBuild(
        BuildInProcessShards(config.value(), options.value(), shards, args.keep_shards, &progress),
        args.output, &progress);
  }
  return FinishBuild(BuildTable(config.value(), options.value(), &progress), args.output,
                     &progress);
}

#ifdef CTAB_WITH_MPI
// MPI_Init and MPI_Abort belong here, in the command's main path, never in
// the library (mpi_build.h).
int RunMpiBuild(int argc, char** argv, const BuildArgs& args) {
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    std::fprintf(stderr, "ctab-build build: MPI_Init_thread failed\n");
    return 1;
  }
  const int rank = MpiRank();
  const bool root = rank == 0;
  auto fail = [&](const Status& s, int code) {
    std::fprintf(stderr, "ctab-build build (rank %d): %s\n", rank, s.ToString().c_str());
    // Other ranks may be blocked waiting for this one: only an abort frees them.
    MPI_Abort(MPI_COMM_WORLD, code);
    return code;
  };
  // Every rank gets the config from rank 0; errors are the same everywhere,
  // so every rank returns without anyone waiting.
  Result<std::string> text = MpiBroadcastFile(args.config_path);
  Result<CellConfig> config = text.ok() ? ParseCellConfig(text.value(), args.config_path)
                                        : Result<CellConfig>(text.status());
  Result<BuildOptions> options =
      config.ok() ? ResolveOptions(config.value(), args, 1) : Result<BuildOptions>(config.status());
  if (!options.ok()) {
    if (root) std::fprintf(stderr, "ctab-build build: %s\n", options.status().message().c_str());
    MPI_Finalize();
    return 1;
  }
  InstallInterruptHandler(root && !args.quiet);
  ConsoleProgress progress(ProgressOptions{.quiet = args.quiet || !root,
                                           .label = "build (shards)",
                                           .cells_total = CellsOfBuild(config.value())});
  const int size = MpiSize();
  const uint32_t shards = args.shards > 0
                              ? args.shards
                              : kShardsPerWorker * static_cast<uint32_t>(std::max(1, size - 1));
  Result<std::optional<TableContent>> table =
      MpiBuildTable(config.value(), options.value(), shards, &progress);
  if (!table.ok()) {
    progress.Finish(false);
    if (table.status().code() == StatusCode::kCancelled || InterruptRequested()) {
      if (root) std::fprintf(stderr, "ctab-build build: cancelled; no table written\n");
      return fail(table.status(), kInterruptedExitCode);
    }
    // A failed shard or merge: rank 0 stopped every worker (mpi_build.h),
    // so all ranks can finish cleanly. MPI failures (kIoError) or an error
    // on a worker rank may leave ranks waiting: abort.
    if (!root || table.status().code() == StatusCode::kIoError) return fail(table.status(), 1);
    std::fprintf(stderr, "ctab-build build: %s\n", table.status().ToString().c_str());
    MPI_Finalize();
    return 1;
  }
  int code = 0;
  if (root) code = FinishBuild(std::move(table.value().value()), args.output, &progress);
  MPI_Finalize();
  return code;
}
#endif

}  // namespace

int RunBuild(int argc, char** argv) {
  BuildArgs args;
  if (const int code = ParseBuildArgs(argc, argv, &args); code != 0) return code < 0 ? 0 : code;
  if (!args.mpi) return RunLocalBuild(args);
#ifdef CTAB_WITH_MPI
  return RunMpiBuild(argc, argv, args);
#else
  std::fprintf(stderr,
               "ctab-build build: --mpi: this ctab-build was built without MPI "
               "(configure with -DCTAB_WITH_MPI=ON and Open MPI installed)\n");
  return 2;
#endif
}

}  // namespace ctab
