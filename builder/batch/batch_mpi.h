// A batch over MPI ranks: `mpirun -np N ctab-build batch MANIFEST --mpi`.
//
// Rank 0 runs the batch (RunBatch with an MpiBatchBuilder): it alone reads
// the manifest, decides what is unchanged, writes the tables and the
// catalogue. For each table to build it broadcasts the table's resolved
// config (its text: the other ranks need no shared file system) with the
// shard count and threads, then every rank takes part in MpiBuildTable
// for it (mpi_build.h), rank 0 dispatching the shards. The other ranks
// only compute, in ServeMpiBatch, until rank 0 broadcasts the end.
//
// Wire (MpiBroadcast): "<shards> <threads>\n<resolved config>" per table;
// an empty message is the end of the batch.
//
// Errors: a table whose shards failed every attempt, or whose merge
// failed, leaves the ranks in step (MpiBuildTable stopped the workers): it
// is counted failed and the batch goes on. On cancellation or an MPI
// failure ranks are left waiting: RunBatch stops, CanContinue() is false,
// and the caller (main) must MPI_Abort, as it must when ServeMpiBatch
// returns an error.
//
// REQUIRES: as mpi_build.h (MPI initialized by main, calls from its thread).
#ifndef CTAB_BUILDER_BATCH_BATCH_MPI_H_
#define CTAB_BUILDER_BATCH_BATCH_MPI_H_

#include <cstdint>

#include "builder/batch/batch_build.h"
#include "common/status.h"

namespace ctab {

// Rank 0's builder. `shards` 0: kShardsPerWorker per worker rank.
class MpiBatchBuilder final : public BatchTableBuilder {
 public:
  explicit MpiBatchBuilder(uint32_t shards) : shards_(shards) {}

  Result<TableContent> Build(const ManifestTable& entry, const BuildOptions& options,
                             ProgressSink* progress) override;
  bool CanContinue() const override { return in_step_; }

  // Tells the other ranks that the batch is over (ServeMpiBatch returns
  // OK). REQUIRES: CanContinue().
  Status Finish();

 private:
  const uint32_t shards_;
  bool in_step_ = true;
};

// Ranks other than 0: the shards of every table rank 0 announces, until
// it announces the end (OK). An error (MPI failed, or a table could not be
// set up on this rank) leaves rank 0 waiting: the caller aborts.
Status ServeMpiBatch();

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_BATCH_MPI_H_
