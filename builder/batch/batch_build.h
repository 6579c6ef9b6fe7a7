// A batch: every table of a manifest built into one directory, skipping the
// tables whose key (table_key.h) already has a complete file there, each
// key built once however many entries share it, with one progress display
// and the catalogue (catalogue.h) kept up to date after every table.
//
// Invariant: the directory never holds a partial table (each is written to
// a temporary file and renamed), and its catalogue lists exactly the
// manifest entries whose table is complete; an interrupted batch therefore
// keeps every table it finished, and the next run starts from them. A
// table is built by the same routes as `ctab-build build` (in process, in
// process shards, worker processes, or MPI ranks through a
// BatchTableBuilder), so its bytes are that command's for the entry's
// resolved config (written next to it).
#ifndef CTAB_BUILDER_BATCH_BATCH_BUILD_H_
#define CTAB_BUILDER_BATCH_BATCH_BUILD_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "builder/batch/catalogue.h"
#include "builder/batch/manifest.h"
#include "builder/shard/build_api.h"
#include "common/format/table_content.h"
#include "common/status.h"

namespace ctab {

// Builds a batch's tables some other way than the routes of `ctab-build
// build` on this machine (over MPI ranks: batch_mpi.h). The table must have
// the bytes those routes give for the entry's resolved config.
class BatchTableBuilder {
 public:
  virtual ~BatchTableBuilder() = default;
  // The table of `entry` (build_time_unix unset); options as RunBatch
  // resolved them.
  virtual Result<TableContent> Build(const ManifestTable& entry, const BuildOptions& options,
                                     ProgressSink* progress) = 0;
  // After a failed Build: false when no further table can be built (ranks
  // left out of step); RunBatch then stops and returns that failure
  // instead of counting it and going on.
  virtual bool CanContinue() const { return true; }
};

struct BatchOptions {
  std::string out_dir;
  int processes = 1;            // > 1: worker processes, as `build --processes`
  int threads = -1;             // -1: all cores (P = 1) or cores / P
  uint32_t shards = 0;          // 0: not given (see `build --shards`)
  bool force = false;           // rebuild every table, unchanged or not
  bool three_valued = true;     // --cells: three-valued tables (MakeThreeValued) or two
  uint64_t verify_samples = 0;  // > 0: verify each table with this many queries
  // The ctab-build binary that workers and verify run.
  std::string ctab_build = "/proc/self/exe";
  // Not null: builds every table (processes and shards are then its own).
  BatchTableBuilder* builder = nullptr;
};

// What happened to one key of the batch, for the command's log.
struct BatchEvent {
  enum class Kind { kBuilt, kUnchanged, kVerified, kFailed };
  Kind kind = Kind::kBuilt;
  size_t index = 0;                       // 1-based among the batch's distinct tables
  size_t count = 0;                       // distinct tables
  const CatalogueEntry* entry = nullptr;  // the first entry of the key
  std::vector<std::string> also;          // other "cell/variant" sharing the key
  std::string error;                      // kFailed
};

struct BatchSummary {
  size_t entries = 0;   // manifest tables
  size_t distinct = 0;  // keys
  size_t built = 0;
  size_t unchanged = 0;
  size_t failed = 0;           // builds that failed (the others went on)
  size_t verify_failures = 0;  // tables with a false negative
  Catalogue catalogue;
};

// Runs the batch. `progress` receives the batch's total (the weights of the
// tables to build) and every table's share; `log` (may be empty) each event.
// kCancelled when interrupted (the catalogue then lists what was finished);
// kInvalidArgument for a manifest entry no build accepts, before building.
Result<BatchSummary> RunBatch(const Manifest& manifest, const BatchOptions& options,
                              ProgressSink* progress,
                              const std::function<void(const BatchEvent&)>& log);

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_BATCH_BUILD_H_
