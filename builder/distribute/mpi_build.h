// Builds across MPI ranks: `mpirun -np N ctab-build build CONFIG -o T --mpi`.
//
// Rank 0 is the dispatcher: it hands task (shard) indices out one at a time
// to whichever worker rank asks next, so uneven shards balance; workers
// compute a shard in process (with their own OpenMP threads) and send its
// bytes back; rank 0 merges and the caller writes the table. With N = 1,
// rank 0 computes every shard itself. With N > 1 rank 0 computes no shard
// (only, first, the robot cells every rank needs; see MpiBuildTable): it
// sleeps between polls (a blocking MPI receive would spin a core that a
// worker on the same machine needs).
//
// Wire protocol (MPI_COMM_WORLD; integers are MPI_INT64_T, shard bytes
// MPI_BYTE, which assumes ranks of one byte order: a homogeneous cluster):
//   worker -> 0, kTagResult: int64[3] {task, status code, byte count};
//     task = -1 is "ready" (first message). Then, when byte count > 0,
//     ceil(count / chunk_bytes) messages of kTagChunk with the bytes:
//     the shard file when status code = 0, else the error message.
//   0 -> worker, kTagAssign: int64 task, or -1 = stop.
// A worker that fails a task reports the error and asks for more; rank 0
// reassigns the task (up to max_attempts attempts in all), then gives up
// with an error. A rank that crashes takes the job down with it (Open MPI's
// default error handler); MPI cannot recover from that without ULFM.
//
// Errors: when a task runs out of attempts, rank 0 waits for the tasks
// still running, stops every worker and returns the error (all ranks
// return; workers return OK). On cancellation or an MPI failure rank 0
// returns at once and workers are left waiting for an assignment: the
// caller (main, never a library) must then MPI_Abort.
//
// REQUIRES for everything here: MPI initialized by the caller's main with at
// least MPI_THREAD_FUNNELED, and calls made from the thread that did it.
// Every function is collective over MPI_COMM_WORLD.
#ifndef CTAB_BUILDER_DISTRIBUTE_MPI_BUILD_H_
#define CTAB_BUILDER_DISTRIBUTE_MPI_BUILD_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

// MPI counts are int; 64 MiB chunks stay far below INT_MAX and keep each
// message a size every transport handles well.
inline constexpr int64_t kMpiChunkBytes = int64_t{1} << 26;

int MpiRank();
int MpiSize();

// Rank 0 reads `path`; every rank gets its bytes (or the same error), so
// worker nodes need no shared file system for the config.
Result<std::string> MpiBroadcastFile(const std::string& path);

// Rank 0's `at_root` (bytes or an error; what other ranks pass is ignored)
// on every rank. The other ranks wait by polling with sleeps, so a rank
// waiting while rank 0 works leaves the cores to it.
Result<std::string> MpiBroadcast(Result<std::string> at_root);

struct MpiTaskOptions {
  int max_attempts = 3;              // per task; 3 = survives two failures
  ProgressSink* progress = nullptr;  // rank 0: one unit per finished task
  // Names task k in messages, e.g. "shard 3/8". Empty: "task k".
  std::function<std::string(uint32_t task)> task_name;
  // Rank 0: one line per failure and retry. Empty: printed on stderr.
  std::function<void(const std::string&)> log;
  // Bytes per message of a result. REQUIRES: the same on every rank, in
  // [1, INT_MAX]. Tests make it tiny to cross chunk boundaries.
  int64_t chunk_bytes = kMpiChunkBytes;
};

using MpiTaskFn = std::function<Result<std::string>(uint32_t task)>;

// Runs tasks 0 .. task_count-1 (task_count is read on rank 0 only) over the
// ranks. Rank 0 returns the outputs indexed by task; other ranks return an
// empty vector once rank 0 stops them (or their own error if MPI fails).
// Errors at rank 0: kCancelled when progress->Cancelled(); kInternal when a
// task failed max_attempts times (the message lists the failures).
Result<std::vector<std::string>> RunMpiTasks(uint32_t task_count, const MpiTaskFn& compute,
                                             const MpiTaskOptions& options);

// The whole build: the robot cells computed once at rank 0 (with
// options.threads) and broadcast to every rank (robot_cells_file.h bytes;
// the waiting ranks poll with sleeps), every shard of `shard_count` via
// RunMpiTasks from those cells, then MergeShards at rank 0. Rank 0 returns the table (build_time_unix unset);
// other ranks return nullopt. REQUIRES: config validated, same config,
// options and shard_count on every rank.
Result<std::optional<TableContent>> MpiBuildTable(const CellConfig& config,
                                                  const BuildOptions& options, uint32_t shard_count,
                                                  ProgressSink* progress);

}  // namespace ctab

#endif  // CTAB_BUILDER_DISTRIBUTE_MPI_BUILD_H_
