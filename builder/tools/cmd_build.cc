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

#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "builder/distribute/local_build.h"
#include "builder/tools/progress.h"
#include "common/format/table_writer.h"
#include "builder/config/cell_config.h"
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "builder/tools/build_flags.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"

#ifdef CTAB_WITH_MPI
#include <mpi.h>

#include "builder/distribute/mpi_build.h"
#endif

namespace ctab {
namespace {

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
  // --cells three (default): a three-valued table (format version 3:
  // colliding and boundary cells, the exact model for the latter); two:
  // the conservative two-valued table (format version 2).
  bool three_valued = true;
};

// Returns nullopt to go on, else the exit code (help printed, or usage error).
std::optional<int> ParseBuildArgs(int argc, char** argv, BuildArgs* a) {
  auto app = cli::MakeApp(
      "ctab-build build",
      "Builds the collision table of CONFIG. The table's bytes do not depend on how\n"
      "it was built (processes, threads, shards, ranks).\n"
      "Under MPI: mpirun -np N ctab-build build CONFIG -o TABLE --mpi [OPTIONS]");
  app->add_option("CONFIG", a->config_path, "the cell config (YAML)")->required();
  cli::AddOutput(*app, &a->output, "TABLE", "the table file to write (atomically)")->required();
  cli::AddProcesses(*app, &a->processes);
  cli::AddThreads(*app, &a->threads, "all cores for P = 1, else cores / P, at least 1");
  cli::AddShards(*app, &a->shards, "4 per process or worker rank");
  app->add_flag("--mpi", a->mpi, "run under mpirun: rank 0 hands out shards and writes the table");
  AddTableFlags(*app, &a->table_flags);
  app->add_option("--keep-shards", a->keep_shards,
                  "keep the shard files in DIR (created if missing); with --processes also the "
                  "robot cells (robot-cells.ctabcells, for `ctab-build shard --robot-cells`)")
      ->type_name("DIR");
  AddCells(*app, &a->three_valued);
  cli::AddQuiet(*app, &a->quiet);
  app->footer(
      "Progress: a bar on a terminal, plain lines otherwise, after the first second.\n"
      "Ctrl-C stops the build (exit 130) and writes no table; a second Ctrl-C quits at\n"
      "once.\n"
      "The table records the build time: $SOURCE_DATE_EPOCH if set, else now.");
  app->callback([a] {
    if (a->mpi && a->processes > 1) {
      throw CLI::ValidationError("--mpi", "excludes --processes P > 1 (use mpirun -np)");
    }
  });
  return cli::Parse(*app, argc, argv);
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

// Reports the end of a build and writes the table; returns the exit code.
int FinishBuild(Result<TableContent> table, const std::string& output, ConsoleProgress* progress,
                const CellConfig* three_valued_config = nullptr, int threads = 0) {
  if (table.ok()) {
    Result<int64_t> when = BuildTimeUnix();
    Status written = when.ok() ? Status::Ok() : when.status();
    if (written.ok() && three_valued_config != nullptr) {
      // After the merge, whatever route built the shards: the not-free
      // cells are final, the colliding subset and the model are added.
      written = MakeThreeValued(*three_valued_config, threads, &table.value());
      progress->Mark("three-valued cells");
    }
    if (written.ok()) {
      table->build_time_unix = when.value();
      written = WriteTable(table.value(), output);
      progress->Mark("table written");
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
  if (config.pairs_auto && MakeExactChecker(config).pairs().empty()) {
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
    return cli::kExitUsage;
  }
  InstallInterruptHandler(!args.quiet);
  ConsoleProgress progress(ProgressOptions{
      .quiet = args.quiet, .label = "build", .cells_total = CellsOfBuild(config.value())});
  const CellConfig* three = args.three_valued ? &config.value() : nullptr;
  if (args.processes > 1) {
    const uint32_t shards = args.shards > 0 ? args.shards : kShardsPerWorker * args.processes;
    ProcessBuildOptions processes;
    processes.config_path = args.config_path;
    processes.processes = args.processes;
    processes.shards = shards;
    processes.keep_dir = args.keep_shards;
    processes.worker_flags = TableOptionsToArgs(options.value().table);
    return FinishBuild(BuildInProcesses(config.value(), options.value(), processes, &progress),
                       args.output, &progress, three, options.value().threads);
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
        args.output, &progress, three, options.value().threads);
  }
  return FinishBuild(BuildTable(config.value(), options.value(), &progress), args.output,
                     &progress, three, options.value().threads);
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
  if (root) {
    code = FinishBuild(std::move(table.value().value()), args.output, &progress,
                       args.three_valued ? &config.value() : nullptr, options.value().threads);
  }
  MPI_Finalize();
  return code;
}
#endif

}  // namespace

int RunBuild(int argc, char** argv) {
  BuildArgs args;
  if (const std::optional<int> code = ParseBuildArgs(argc, argv, &args)) return *code;
  if (!args.mpi) return RunLocalBuild(args);
#ifdef CTAB_WITH_MPI
  return RunMpiBuild(argc, argv, args);
#else
  std::fprintf(stderr,
               "ctab-build build: --mpi: this ctab-build was built without MPI "
               "(configure with -DCTAB_WITH_MPI=ON and Open MPI installed)\n");
  return cli::kExitUsage;
#endif
}

}  // namespace ctab
