// ctab-build batch MANIFEST [-o DIR] [options]: every table of a manifest
// (builder/batch/manifest.h) into DIR, incrementally, with one progress
// display and DIR/catalogue.json (builder/batch/batch_build.h); with --mpi,
// under mpirun, each table over the ranks (builder/batch/batch_mpi.h).
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include "builder/batch/batch_build.h"
#include "builder/batch/manifest.h"
#include "builder/distribute/interrupt.h"
#include "builder/tools/build_flags.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"
#include "builder/tools/progress.h"

#ifdef CTAB_WITH_MPI
#include <mpi.h>

#include "builder/batch/batch_mpi.h"
#include "builder/distribute/mpi_build.h"
#endif

namespace ctab {
namespace {

// Verify queries per table: what `ctab-build verify --samples` takes, bounded
// so that a typo cannot start a day-long batch.
constexpr int64_t kMaxVerifySamples = int64_t{1} << 32;

struct BatchArgs {
  std::string manifest;
  BatchOptions options;
  bool mpi = false;
  bool quiet = false;
};

// Returns nullopt to go on, else the exit code (help printed, or usage error).
std::optional<int> ParseBatchArgs(int argc, char** argv, BatchArgs* a) {
  auto app = cli::MakeApp(
      "ctab-build batch",
      "Builds every cell and variant MANIFEST lists into DIR. A table is named and\n"
      "keyed by what determines its bytes (config hash, table options, format and\n"
      "builder version): one whose key is already in DIR is not rebuilt, entries with\n"
      "the same key share one build. DIR/catalogue.json and catalogue.csv list every\n"
      "table.\n"
      "Under MPI: mpirun -np N ctab-build batch MANIFEST [-o DIR] --mpi [OPTIONS]");
  app->add_option("MANIFEST", a->manifest, "the line's manifest (YAML)")->required();
  cli::AddOutput(*app, &a->options.out_dir, "DIR",
                 "the output directory, created if missing (default: MANIFEST's name with "
                 ".tables, in the current directory)");
  cli::AddProcesses(*app, &a->options.processes);
  cli::AddThreads(*app, &a->options.threads,
                  "as many tables side by side as cores, one thread each");
  cli::AddShards(*app, &a->options.shards, "as `ctab-build build`");
  app->add_flag("--mpi", a->mpi,
                "run under mpirun: every table over the ranks, rank 0 hands out shards and "
                "writes the tables and catalogue");
  app->add_flag("--force", a->options.force, "rebuild every table");
  AddCells(*app, &a->options.three_valued);
  app->add_option("--verify", a->options.verify_samples,
                  "run `ctab-build verify` on each table with N uniform queries (N/10 "
                  "boundary, N/100 motions); exit 1 on any false negative")
      ->check(cli::IntRange(1, kMaxVerifySamples))
      ->type_name("N");
  cli::AddQuiet(*app, &a->quiet)->description("no progress and no per-table lines on stderr");
  app->footer(
      "Ctrl-C stops the batch (exit 130): every finished table stays, with its\n"
      "catalogue entry, and no partial one is left. The tables record\n"
      "$SOURCE_DATE_EPOCH if set.");
  app->callback([a] {
    if (a->mpi && a->options.processes > 1) {
      throw CLI::ValidationError("--mpi", "excludes --processes P > 1 (use mpirun -np)");
    }
  });
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return code;
  if (a->options.out_dir.empty()) {
    a->options.out_dir = std::filesystem::path(a->manifest).stem().string() + ".tables";
  }
  return std::nullopt;
}

std::string EventLine(const BatchEvent& ev) {
  const CatalogueEntry& e = *ev.entry;
  char head[64];
  std::snprintf(head, sizeof(head), "[%zu/%zu] ", ev.index, ev.count);
  std::string line = std::string("batch: ") + head + e.cell + "/" + e.variant + "  ";
  char figures[128];
  switch (ev.kind) {
    case BatchEvent::Kind::kBuilt:
      std::snprintf(figures, sizeof(figures), "built in %.1fs, %llu bytes", e.build_seconds,
                    static_cast<unsigned long long>(e.bytes));
      line += figures;
      break;
    case BatchEvent::Kind::kUnchanged:
      line += "unchanged";
      break;
    case BatchEvent::Kind::kVerified:
      line += "unchanged, verified";
      break;
    case BatchEvent::Kind::kFailed:
      line += "FAILED: " + ev.error;
      break;
  }
  if (ev.kind != BatchEvent::Kind::kFailed && e.verify) {
    std::snprintf(figures, sizeof(figures), ", verify %s (FN %llu, false alarms %.3f%%)",
                  e.verify->pass ? "PASS" : "FAIL",
                  static_cast<unsigned long long>(e.verify->false_negatives()),
                  e.verify->false_alarm_percent);
    line += figures;
  }
  line += "  " + e.file;
  for (const std::string& other : ev.also) line += " (also " + other + ")";
  return line;
}

// The batch itself, in this process (rank 0 of an MPI batch too, with
// args.options.builder set); returns the exit code.
int RunBatchHere(const BatchArgs& args) {
  Result<Manifest> manifest = LoadManifest(args.manifest);
  if (!manifest.ok()) {
    std::fprintf(stderr, "ctab-build batch: %s\n", manifest.status().message().c_str());
    return 1;
  }
  ConsoleProgress progress(ProgressOptions{.quiet = args.quiet, .label = "batch"});
  auto log = [&](const BatchEvent& ev) {
    if (!args.quiet || ev.kind == BatchEvent::Kind::kFailed) {
      std::fprintf(stderr, "%s\n", EventLine(ev).c_str());
    }
  };
  Result<BatchSummary> summary = RunBatch(manifest.value(), args.options, &progress, log);
  progress.Finish(summary.ok());
  if (!summary.ok()) {
    if (summary.status().code() == StatusCode::kCancelled || InterruptRequested()) {
      std::fprintf(stderr,
                   "ctab-build batch: cancelled; the finished tables and their catalogue are "
                   "in %s, no partial table\n",
                   args.options.out_dir.c_str());
      return kInterruptedExitCode;
    }
    std::fprintf(stderr, "ctab-build batch: %s\n", summary.status().message().c_str());
    return summary.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  const BatchSummary& s = summary.value();
  std::printf(
      "batch: %zu tables (%zu distinct): %zu built, %zu unchanged, %zu failed%s; catalogue "
      "%s/catalogue.json\n",
      s.entries, s.distinct, s.built, s.unchanged, s.failed,
      s.verify_failures > 0 ? ", FALSE NEGATIVES in verify" : "", args.options.out_dir.c_str());
  return s.failed > 0 || s.verify_failures > 0 ? 1 : 0;
}

#ifdef CTAB_WITH_MPI
// MPI_Init and MPI_Abort belong here, in the command's main path, never in
// the library (mpi_build.h). Only rank 0 reads the manifest and touches the
// output directory; the others compute the shards it hands out.
int RunMpiBatch(int argc, char** argv, BatchArgs args) {
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    std::fprintf(stderr, "ctab-build batch: MPI_Init_thread failed\n");
    return 1;
  }
  const int rank = MpiRank();
  InstallInterruptHandler(rank == 0 && !args.quiet);
  if (rank != 0) {
    if (Status s = ServeMpiBatch(); !s.ok()) {
      std::fprintf(stderr, "ctab-build batch (rank %d): %s\n", rank, s.ToString().c_str());
      // Rank 0 may be waiting for this rank: only an abort frees it.
      MPI_Abort(MPI_COMM_WORLD, 1);
      return 1;
    }
    MPI_Finalize();
    return 0;
  }
  MpiBatchBuilder builder(args.options.shards);
  args.options.builder = &builder;
  int code = RunBatchHere(args);
  // Whatever the outcome, the other ranks wait for the next table or the
  // end: tell them, unless they are stuck mid-table (then abort).
  if (!builder.CanContinue() || !builder.Finish().ok()) {
    MPI_Abort(MPI_COMM_WORLD, code != 0 ? code : 1);
    return code != 0 ? code : 1;
  }
  MPI_Finalize();
  return code;
}
#endif

}  // namespace

int RunBatchCommand(int argc, char** argv) {
  BatchArgs args;
  if (const std::optional<int> code = ParseBatchArgs(argc, argv, &args)) return *code;
  if (args.mpi) {
#ifdef CTAB_WITH_MPI
    return RunMpiBatch(argc, argv, std::move(args));
#else
    std::fprintf(stderr,
                 "ctab-build batch: --mpi: this ctab-build was built without MPI "
                 "(configure with -DCTAB_WITH_MPI=ON and Open MPI installed)\n");
    return cli::kExitUsage;
#endif
  }
  InstallInterruptHandler(!args.quiet);
  return RunBatchHere(args);
}

}  // namespace ctab
