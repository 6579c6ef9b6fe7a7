// ctab-build shard: computes one shard of a build into a shard file.
//
// Run by hand to spread a build over machines without MPI (then `merge`),
// and by `build --processes P` as its worker process.
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "builder/shard/build_api.h"
#include "builder/distribute/process_pool.h"
#include "builder/tools/progress.h"
#include "builder/sample/robot_cells_file.h"
#include "builder/shard/shard_computer.h"
#include "common/format/table_writer.h"
#include "builder/config/cell_config.h"
#include "builder/tools/build_flags.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"

namespace ctab {
namespace {

// The test hooks, for the help text.
constexpr char kTestHooks[] =
    "Test hook (for fault-injection tests only): CTAB_TEST_KILL_SHARD=K[:N] makes the\n"
    "process computing shard K kill itself with SIGKILL, before writing its file,\n"
    "on attempts 1..N (default N = 1; see --attempt). CTAB_TEST_EXIT0_SHARD=K[:N]\n"
    "makes it exit 0 instead, without writing (or, with --serve, reporting) it.\n"
    "CTAB_TEST_EXPECT_ROBOT_CELLS=1 makes a shard without --robot-cells fail (tests\n"
    "that workers use the file). Never set them otherwise.";

// "K/S" with 0 <= K < S <= kMaxShards.
std::optional<ShardSpec> ParseShardSpec(const std::string& text) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return std::nullopt;
  const std::optional<int64_t> s = cli::ParseDecimal(text.substr(slash + 1), 1, cli::kMaxShards);
  const std::optional<int64_t> k =
      cli::ParseDecimal(text.substr(0, slash), 0, cli::kMaxShards - 1);
  if (!s || !k || *k >= *s) return std::nullopt;
  return ShardSpec{static_cast<uint32_t>(*k), static_cast<uint32_t>(*s)};
}

// The fault-injection hooks documented in the usage: true when the process
// computing shard `spec`, attempt `attempt`, must die (CTAB_TEST_KILL_SHARD)
// or exit 0 without its file (CTAB_TEST_EXIT0_SHARD), per `variable`.
bool TestHookBites(const char* variable, ShardSpec spec, int64_t attempt) {
  const char* env = std::getenv(variable);
  if (env == nullptr || *env == '\0') return false;
  const std::string text = env;
  const size_t colon = text.find(':');
  const std::optional<int64_t> k = cli::ParseDecimal(text.substr(0, colon), 0, cli::kMaxShards);
  const std::optional<int64_t> n = colon == std::string::npos
                                       ? std::optional<int64_t>(1)
                                       : cli::ParseDecimal(text.substr(colon + 1), 0, 1 << 30);
  if (!k || !n) {
    std::fprintf(stderr, "ctab-build shard: ignoring malformed %s='%s'\n", variable, env);
    return false;
  }
  return *k == spec.index && attempt <= *n;
}

// `--serve S`: the persistent worker of `build --processes` (process_pool.h,
// serve mode). The set-up (config, robot cells, samplers, plan) is made
// once; each task line names a shard of S, computed into its file and
// reported finished. Returns the exit code.
int Serve(const CellConfig& config, const BuildOptions& options,
          const std::optional<PreparedRobotCells>& read_cells, uint32_t shard_count,
          int progress_fd) {
  signal(SIGPIPE, SIG_IGN);  // a parent gone away is noticed by PDEATHSIG, not here
  std::unique_ptr<ShardComputer> computer;
  {
    // Computed here only when no --robot-cells file was given; freed with
    // this scope either way (the computer keeps the cells it needs).
    const PreparedRobotCells computed =
        read_cells ? PreparedRobotCells()
                   : PrepareRobotCells(config, options.swept, options.threads);
    TimelineSink marks;
    Result<std::unique_ptr<ShardComputer>> made =
        ShardComputer::Create(config, options, read_cells ? *read_cells : computed, &marks);
    if (!made.ok()) {
      std::fprintf(stderr, "ctab-build shard --serve: %s\n", made.status().ToString().c_str());
      return 1;
    }
    computer = std::move(made).value();
  }
  for (;;) {
    Result<std::optional<WorkerLaunch>> next = ReadServedTask(kWorkerTaskFd);
    if (!next.ok()) {
      std::fprintf(stderr, "ctab-build shard --serve: %s\n", next.status().ToString().c_str());
      return 1;
    }
    if (!next->has_value()) return 0;  // end of stdin: no more tasks
    const WorkerLaunch& task = **next;
    if (task.task >= shard_count) {
      std::fprintf(stderr, "ctab-build shard --serve: task %u of a %u-shard build\n", task.task,
                   shard_count);
      return 1;
    }
    const ShardSpec spec{task.task, shard_count};
    const std::string label =
        "shard " + std::to_string(spec.index) + "/" + std::to_string(spec.count);
    TimelineMark(label + ": start");
    if (TestHookBites("CTAB_TEST_EXIT0_SHARD", spec, task.attempt)) return 0;
    Result<std::string> bytes = Status::Internal("unset");
    {
      PipeProgressSink sink(progress_fd, TimelineMark);  // this task's counts, from zero
      bytes = computer->Compute(spec, &sink);
    }  // flushed: its last "done" precedes "finished"
    TimelineMark(label + ": computed");
    if (!bytes.ok()) {
      if (bytes.status().code() == StatusCode::kCancelled || InterruptRequested()) {
        return kInterruptedExitCode;
      }
      std::fprintf(stderr, "ctab-build shard --serve: %s: %s\n", label.c_str(),
                   bytes.status().ToString().c_str());
      return 1;
    }
    if (TestHookBites("CTAB_TEST_KILL_SHARD", spec, task.attempt)) raise(SIGKILL);
    Status written = WriteWorkerOutput(task.output_path, bytes.value());
    if (!written.ok()) {
      std::fprintf(stderr, "ctab-build shard --serve: %s\n", written.ToString().c_str());
      return 1;
    }
    ReportTaskFinished(progress_fd, task.task);
    TimelineMark(label + ": written");
  }
}

}  // namespace

int RunShard(int argc, char** argv) {
  std::string config_path, output, robot_cells_path;
  std::optional<ShardSpec> spec;
  TableFlags table_flags;
  int threads = 0;
  bool quiet = false;
  int progress_fd = -1;      // internal: the progress pipe of `build --processes`
  int64_t attempt = 1;       // internal: which attempt of this shard (for the test hook)
  int64_t serve_shards = 0;  // internal: --serve S (0: not a persistent worker)
  auto app = cli::MakeApp(
      "ctab-build shard",
      "Computes shard K of S (0 <= K < S) of the build of CONFIG into a shard file;\n"
      "`ctab-build merge` turns a complete set of shard files into the table.\n"
      "The worker of `build --processes`: ctab-build shard CONFIG --serve S [OPTIONS]");
  app->add_option("CONFIG", config_path, "the cell config (YAML)")->required();
  app->add_option_function<std::string>(
         "--shard", [&spec](const std::string& v) { spec = ParseShardSpec(v); },
         "which shard, of how many")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            return ParseShardSpec(v) ? "" : "must be K/S with 0 <= K < S <= " +
                                                std::to_string(cli::kMaxShards) + ", got '" +
                                                v + "'";
          },
          ""))
      ->type_name("K/S");
  cli::AddOutput(*app, &output, "FILE", "the shard file to write (atomically)");
  app->add_option("--serve", serve_shards,
                  "persistent worker of `build --processes` (needs --progress-fd): sets up "
                  "once, then computes the shards of S named by the lines \"K ATTEMPT FILE\" "
                  "on stdin, one after another, reporting each on the progress fd; exits 0 at "
                  "end of stdin (process_pool.h)")
      ->check(cli::IntRange(1, cli::kMaxShards))
      ->type_name("S");
  cli::AddThreads(*app, &threads, "all cores");
  app->add_option("--robot-cells", robot_cells_path,
                  "read the robot cells (every robot cell's swept bodies) from FILE instead of "
                  "computing them: the file that `build --processes` writes to its work "
                  "directory (kept with --keep-shards). Refused if corrupt or computed for "
                  "another config, grid or swept options. Same shard bytes.")
      ->type_name("FILE");
  AddTableFlags(*app, &table_flags);
  cli::AddQuiet(*app, &quiet);
  app->add_option("--progress-fd", progress_fd,
                  "internal (build --processes): report progress on this pipe")
      ->check(cli::IntRange(0, 1 << 20))
      ->type_name("FD");
  app->add_option("--attempt", attempt,
                  "internal (build --processes): which attempt of this shard, for the test hooks")
      ->check(cli::IntRange(1, 1 << 30))
      ->type_name("N");
  app->footer(kTestHooks);
  app->callback([&] {
    if (serve_shards > 0) {
      if (spec || !output.empty()) {
        throw CLI::ValidationError("--serve", "takes its shards from stdin: no --shard or -o");
      }
      if (progress_fd < 0) throw CLI::ValidationError("--serve", "needs --progress-fd");
    } else {
      if (!spec) throw CLI::RequiredError("--shard");
      if (output.empty()) throw CLI::RequiredError("--output");
    }
  });
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;

  TimelineMark(spec ? "shard " + std::to_string(spec->index) + ": start" : "serve: start");
  Result<CellConfig> config = LoadCellConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "ctab-build shard: %s\n", config.status().message().c_str());
    return 1;
  }
  Result<TableOptions> table = ApplyTableFlags(config->table, table_flags);
  if (!table.ok()) {
    std::fprintf(stderr, "ctab-build shard: %s\n", table.status().message().c_str());
    return cli::kExitUsage;
  }
  BuildOptions options;
  options.table = table.value();
  options.threads = threads;
  // Read before anything is computed, so a bad file fails at once;
  // ComputeShard checks it against this build.
  if (robot_cells_path.empty() && std::getenv("CTAB_TEST_EXPECT_ROBOT_CELLS") != nullptr) {
    std::fprintf(stderr, "ctab-build shard: CTAB_TEST_EXPECT_ROBOT_CELLS: no --robot-cells\n");
    return 1;
  }
  std::optional<PreparedRobotCells> cells;
  if (!robot_cells_path.empty()) {
    Result<PreparedRobotCells> read = ReadRobotCellsFile(robot_cells_path);
    if (!read.ok()) {
      std::fprintf(stderr, "ctab-build shard: %s\n", read.status().ToString().c_str());
      return 1;
    }
    cells = std::move(read).value();
    TimelineMark("robot cells read");
  }

  // A worker of `build --processes` reports on its pipe and stays quiet:
  // the parent announces the interrupt and draws the progress.
  InstallInterruptHandler(!quiet && progress_fd < 0);
  if (serve_shards > 0) {
    return Serve(config.value(), options, cells, static_cast<uint32_t>(serve_shards), progress_fd);
  }
  const std::string label =
      "shard " + std::to_string(spec->index) + "/" + std::to_string(spec->count);
  std::unique_ptr<ConsoleProgress> console;
  std::unique_ptr<PipeProgressSink> pipe;
  ProgressSink* sink;
  if (progress_fd >= 0) {
    signal(SIGPIPE, SIG_IGN);  // a parent gone away is noticed by PDEATHSIG, not here
    pipe = std::make_unique<PipeProgressSink>(progress_fd, TimelineMark);
    sink = pipe.get();
  } else {
    console = std::make_unique<ConsoleProgress>(ProgressOptions{.quiet = quiet, .label = label});
    sink = console.get();
  }

  Result<std::string> bytes =
      cells ? ComputeShard(config.value(), options, spec.value(), *cells, sink)
            : ComputeShard(config.value(), options, spec.value(), sink);
  TimelineMark("shard " + std::to_string(spec->index) + ": computed");
  if (pipe) pipe->Flush();
  if (console) console->Finish(bytes.ok());
  if (!bytes.ok()) {
    if (bytes.status().code() == StatusCode::kCancelled || InterruptRequested()) {
      if (progress_fd < 0) std::fprintf(stderr, "ctab-build shard: cancelled; no file written\n");
      return kInterruptedExitCode;
    }
    std::fprintf(stderr, "ctab-build shard: %s: %s\n", label.c_str(),
                 bytes.status().ToString().c_str());
    return 1;
  }
  if (TestHookBites("CTAB_TEST_KILL_SHARD", spec.value(), attempt)) raise(SIGKILL);
  if (TestHookBites("CTAB_TEST_EXIT0_SHARD", spec.value(), attempt)) return 0;
  Status written = WriteFileAtomically(output, bytes.value());
  if (!written.ok()) {
    std::fprintf(stderr, "ctab-build shard: %s\n", written.ToString().c_str());
    return 1;
  }
  TimelineMark("shard " + std::to_string(spec->index) + ": written");
  return 0;
}

}  // namespace ctab
