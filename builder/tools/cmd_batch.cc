// ctab-build batch MANIFEST [-o DIR] [options]: every table of a manifest
// (builder/batch/manifest.h) into DIR, incrementally, with one progress
// display and DIR/catalogue.json (builder/batch/batch_build.h); with --mpi,
// under mpirun, each table over the ranks (builder/batch/batch_mpi.h).
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>

#include "builder/batch/batch_build.h"
#include "builder/batch/manifest.h"
#include "builder/distribute/interrupt.h"
#include "builder/tools/build_flags.h"
#include "builder/tools/commands.h"
#include "builder/tools/progress.h"

#ifdef CTAB_WITH_MPI
#include <mpi.h>

#include "builder/batch/batch_mpi.h"
#include "builder/distribute/mpi_build.h"
#endif

namespace ctab {
namespace {

constexpr int64_t kMaxProcesses = 1024;
// Verify queries per table: what `ctab-build verify --samples` takes, bounded
// so that a typo cannot start a day-long batch.
constexpr int64_t kMaxVerifySamples = int64_t{1} << 32;

void PrintBatchUsage(FILE* out) {
  std::fprintf(out,
               "usage: ctab-build batch MANIFEST [-o DIR] [options]\n"
               "       mpirun -np N ctab-build batch MANIFEST [-o DIR] --mpi [options]\n\n"
               "Builds every cell and variant MANIFEST lists into DIR (default: MANIFEST's name\n"
               "with .tables, in the current directory). A table is named and keyed by what\n"
               "determines its bytes (config hash, table options, format and builder version):\n"
               "one whose key is already in DIR is not rebuilt, entries with the same key share\n"
               "one build. DIR/catalogue.json and catalogue.csv list every table.\n\n"
               "options:\n"
               "  -o, --output DIR      the output directory (created if missing)\n"
               "  --processes P         worker processes per table (as `ctab-build build`)\n"
               "  --threads T           OpenMP threads per process (default: as many tables\n"
               "                        side by side as cores, one thread each)\n"
               "  --shards S            shards per table\n"
               "  --mpi                 run under mpirun: every table over the ranks, rank 0\n"
               "                        hands out shards and writes the tables and catalogue\n"
               "  --force               rebuild every table\n"
               "%s"
               "  --verify N            run `ctab-build verify` on each table with N uniform\n"
               "                        queries (N/10 boundary, N/100 motions); exit 1 on any\n"
               "                        false negative\n"
               "  --quiet               no progress and no per-table lines on stderr\n\n"
               "Ctrl-C stops the batch (exit 130): every finished table stays, with its catalogue\n"
               "entry, and no partial one is left. The tables record $SOURCE_DATE_EPOCH if set.\n",
               kCellsFlagHelp);
}

struct BatchArgs {
  std::string manifest;
  BatchOptions options;
  bool mpi = false;
  bool quiet = false;
};

int ParseBatchArgs(int argc, char** argv, BatchArgs* a) {
  FlagCursor args(argc, argv);
  Status error;
  while (!args.Done() && error.ok()) {
    const std::string flag = args.Next();
    if (flag == "--help" || flag == "-h") {
      PrintBatchUsage(stdout);
      return -1;
    } else if (flag == "-o" || flag == "--output") {
      args.StringInto(&a->options.out_dir, &error);
    } else if (flag == "--processes") {
      args.IntInto(1, kMaxProcesses, &a->options.processes, &error);
    } else if (flag == "--threads") {
      args.IntInto(0, kMaxThreads, &a->options.threads, &error);
    } else if (flag == "--shards") {
      args.IntInto(1, kMaxShards, &a->options.shards, &error);
    } else if (flag == "--verify") {
      args.IntInto(1, kMaxVerifySamples, &a->options.verify_samples, &error);
    } else if (ConsumeCellsFlag(flag, &args, &a->options.three_valued, &error)) {
      continue;
    } else if (flag == "--force") {
      a->options.force = true;
    } else if (flag == "--quiet" || flag == "-q") {
      a->quiet = true;
    } else if (flag == "--mpi") {
      a->mpi = true;
    } else if (!flag.empty() && flag[0] == '-') {
      error = Status::InvalidArgument("unknown option '" + flag + "'");
    } else if (a->manifest.empty()) {
      a->manifest = flag;
    } else {
      error = Status::InvalidArgument("unexpected argument '" + flag + "'");
    }
  }
  if (error.ok() && a->manifest.empty()) error = Status::InvalidArgument("missing MANIFEST");
  if (error.ok() && a->mpi && a->options.processes > 1) {
    error = Status::InvalidArgument("--mpi and --processes exclude each other (use mpirun -np)");
  }
  if (!error.ok()) {
    std::fprintf(stderr, "ctab-build batch: %s\n\n", error.message().c_str());
    PrintBatchUsage(stderr);
    return 2;
  }
  if (a->options.out_dir.empty()) {
    a->options.out_dir = std::filesystem::path(a->manifest).stem().string() + ".tables";
  }
  return 0;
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
  if (const int code = ParseBatchArgs(argc, argv, &args); code != 0) return code < 0 ? 0 : code;
  if (args.mpi) {
#ifdef CTAB_WITH_MPI
    return RunMpiBatch(argc, argv, std::move(args));
#else
    std::fprintf(stderr,
                 "ctab-build batch: --mpi: this ctab-build was built without MPI "
                 "(configure with -DCTAB_WITH_MPI=ON and Open MPI installed)\n");
    return 2;
#endif
  }
  InstallInterruptHandler(!args.quiet);
  return RunBatchHere(args);
}

}  // namespace ctab
