#include "builder/distribute/mpi_build.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <deque>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <thread>
#include <utility>

#include "builder/distribute/interrupt.h"
#include "builder/sample/robot_cells_file.h"
#include "builder/shard/shard_computer.h"

namespace ctab {
namespace {

constexpr int kRoot = 0;
constexpr int kTagResult = 1;
constexpr int kTagChunk = 2;
constexpr int kTagAssign = 3;

// Rank 0's sleep between polls for results: tasks take seconds, so 2 ms of
// latency is nothing, and the idle dispatcher uses no measurable CPU.
constexpr auto kPollSleep = std::chrono::milliseconds(2);

Status MpiError(const char* what, int rc) {
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  return Status::IoError(std::string("MPI: ") + what + ": " + std::string(text, len));
}

#define CTAB_MPI_CALL(what, call)                                 \
  do {                                                            \
    const int ctab_rc_ = (call);                                  \
    if (ctab_rc_ != MPI_SUCCESS) return MpiError(what, ctab_rc_); \
  } while (0)

Status SendBytes(const std::string& bytes, int dest, int64_t chunk) {
  for (int64_t off = 0; off < static_cast<int64_t>(bytes.size()); off += chunk) {
    const int n = static_cast<int>(std::min<int64_t>(chunk, bytes.size() - off));
    CTAB_MPI_CALL("send chunk",
                  MPI_Send(bytes.data() + off, n, MPI_BYTE, dest, kTagChunk, MPI_COMM_WORLD));
  }
  return Status::Ok();
}

Status RecvBytes(int64_t size, int source, int64_t chunk, std::string* out) {
  out->assign(static_cast<size_t>(size), '\0');
  for (int64_t off = 0; off < size; off += chunk) {
    const int n = static_cast<int>(std::min<int64_t>(chunk, size - off));
    CTAB_MPI_CALL("receive chunk", MPI_Recv(out->data() + off, n, MPI_BYTE, source, kTagChunk,
                                            MPI_COMM_WORLD, MPI_STATUS_IGNORE));
  }
  return Status::Ok();
}

Status SendResult(int64_t task, const Result<std::string>& r, int64_t chunk) {
  const std::string& payload = r.ok() ? r.value() : r.status().message();
  const int64_t header[3] = {task,
                             static_cast<int64_t>(r.ok() ? StatusCode::kOk : r.status().code()),
                             static_cast<int64_t>(payload.size())};
  CTAB_MPI_CALL("send result", MPI_Send(header, 3, MPI_INT64_T, kRoot, kTagResult, MPI_COMM_WORLD));
  return SendBytes(payload, kRoot, chunk);
}

Status Assign(int dest, int64_t task) {
  CTAB_MPI_CALL("assign", MPI_Send(&task, 1, MPI_INT64_T, dest, kTagAssign, MPI_COMM_WORLD));
  return Status::Ok();
}

Result<std::vector<std::string>> RunWorker(const MpiTaskFn& compute, int64_t chunk) {
  CTAB_RETURN_IF_ERROR(SendResult(-1, std::string(), chunk));  // ready
  for (;;) {
    int64_t task = -1;
    CTAB_MPI_CALL("receive assignment", MPI_Recv(&task, 1, MPI_INT64_T, kRoot, kTagAssign,
                                                 MPI_COMM_WORLD, MPI_STATUS_IGNORE));
    if (task < 0) return std::vector<std::string>();
    CTAB_RETURN_IF_ERROR(SendResult(task, compute(static_cast<uint32_t>(task)), chunk));
  }
}

class Dispatcher {
 public:
  Dispatcher(uint32_t n, const MpiTaskFn& compute, const MpiTaskOptions& options)
      : n_(n), compute_(compute), options_(options), attempts_(n, 0), failures_(n), outputs_(n) {
    for (uint32_t k = 0; k < n; ++k) pending_.push_back(k);
  }

  Result<std::vector<std::string>> Run() {
    if (options_.progress != nullptr) options_.progress->SetTotal(n_);
    return MpiSize() == 1 ? RunLocal() : RunRemote();
  }

 private:
  std::string Name(uint32_t task) const {
    return options_.task_name ? options_.task_name(task) : "task " + std::to_string(task);
  }

  bool Cancelled() const { return options_.progress != nullptr && options_.progress->Cancelled(); }

  // Records a finished attempt; an error only when the task is out of attempts.
  Status Record(uint32_t task, int rank, Result<std::string> r) {
    if (r.ok()) {
      outputs_[task] = std::move(r).value();
      ++finished_;
      if (options_.progress != nullptr) options_.progress->Add(1);
      return Status::Ok();
    }
    if (r.status().code() == StatusCode::kCancelled && Cancelled()) return r.status();
    const std::string failure = "attempt " + std::to_string(attempts_[task]) + " on rank " +
                                std::to_string(rank) + ": " + r.status().ToString();
    failures_[task].push_back(failure);
    if (attempts_[task] < options_.max_attempts) {
      const std::string line = "ctab-build: " + Name(task) + ": " + failure +
                               "; recomputing it (attempt " + std::to_string(attempts_[task] + 1) +
                               " of " + std::to_string(options_.max_attempts) + ")";
      if (options_.log) {
        options_.log(line);
      } else {
        std::fprintf(stderr, "%s\n", line.c_str());
      }
      pending_.push_front(task);
      return Status::Ok();
    }
    std::string message =
        Name(task) + " failed " + std::to_string(attempts_[task]) + " times, giving up:";
    for (const std::string& f : failures_[task]) message += "\n  " + f;
    return Status::Internal(message);
  }

  Result<std::vector<std::string>> RunLocal() {
    while (!pending_.empty()) {
      if (Cancelled()) return Status::Cancelled("build cancelled");
      const uint32_t task = pending_.front();
      pending_.pop_front();
      ++attempts_[task];
      CTAB_RETURN_IF_ERROR(Record(task, kRoot, compute_(task)));
    }
    return std::move(outputs_);
  }

  // A task that runs out of attempts does not leave the workers hanging:
  // rank 0 stops handing out work, collects (and drops) the results still
  // being computed, then stops every worker, so all ranks return.
  // Cancellation and MPI failures return at once (the caller aborts).
  Result<std::vector<std::string>> RunRemote() {
    const int workers = MpiSize() - 1;
    std::vector<int> idle;
    int ready = 0;  // workers heard from at least once
    int busy = 0;   // tasks assigned and not yet returned
    Status failure;
    while ((failure.ok() && finished_ < n_) || ready < workers || busy > 0) {
      if (Cancelled()) return Status::Cancelled("build cancelled");
      int flag = 0;
      MPI_Status st;
      CTAB_MPI_CALL("probe", MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st));
      if (!flag) {
        std::this_thread::sleep_for(kPollSleep);
        continue;
      }
      const int src = st.MPI_SOURCE;
      int64_t header[3];
      CTAB_MPI_CALL("receive result", MPI_Recv(header, 3, MPI_INT64_T, src, kTagResult,
                                               MPI_COMM_WORLD, MPI_STATUS_IGNORE));
      std::string payload;
      CTAB_RETURN_IF_ERROR(RecvBytes(header[2], src, options_.chunk_bytes, &payload));
      if (header[0] < 0) {
        ++ready;
      } else {
        --busy;
        if (!failure.ok()) {
          // Draining after a failure: the result no longer matters.
        } else if (header[0] >= static_cast<int64_t>(n_)) {
          failure = Status::Internal("MPI: rank " + std::to_string(src) +
                                     " returned unknown task " + std::to_string(header[0]));
        } else {
          const auto task = static_cast<uint32_t>(header[0]);
          Result<std::string> r =
              header[1] == 0
                  ? Result<std::string>(std::move(payload))
                  : Result<std::string>(Status(static_cast<StatusCode>(header[1]), payload));
          failure = Record(task, src, std::move(r));
          if (!failure.ok() && failure.code() == StatusCode::kCancelled) return failure;
        }
        if (!failure.ok()) pending_.clear();
      }
      idle.push_back(src);
      // Hand out whatever is pending (a failure may have requeued a task
      // while other workers sat idle).
      while (!idle.empty() && !pending_.empty()) {
        const uint32_t task = pending_.front();
        pending_.pop_front();
        ++attempts_[task];
        CTAB_RETURN_IF_ERROR(Assign(idle.back(), task));
        idle.pop_back();
        ++busy;
      }
    }
    // No task left to run and every worker idle: stop them.
    for (int r : idle) CTAB_RETURN_IF_ERROR(Assign(r, -1));
    if (!failure.ok()) return failure;
    return std::move(outputs_);
  }

  const uint32_t n_;
  const MpiTaskFn& compute_;
  const MpiTaskOptions& options_;
  std::deque<uint32_t> pending_;
  std::vector<int> attempts_;
  std::vector<std::vector<std::string>> failures_;
  std::vector<std::string> outputs_;
  uint32_t finished_ = 0;
};

}  // namespace

int MpiRank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int MpiSize() {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

namespace {

// Rank 0's `at_root` (bytes or an error), on every rank. Wire: int64[2]
// {status code, size}, then the bytes (or the error message) in chunks.
// Ranks other than 0 wait for the header by polling with sleeps, not in a
// blocking MPI_Bcast: rank 0 may compute for seconds first (the robot
// cells), and a blocked receiver spins a core rank 0 needs when ranks share
// a machine.
Result<std::string> BroadcastFromRoot(Result<std::string> at_root) {
  int64_t header[2] = {0, 0};
  std::string bytes;
  if (MpiRank() == kRoot) {
    if (at_root.ok()) {
      bytes = std::move(at_root).value();
    } else {
      bytes = at_root.status().message();
      header[0] = static_cast<int64_t>(at_root.status().code());
    }
    header[1] = static_cast<int64_t>(bytes.size());
  }
  MPI_Request request;
  CTAB_MPI_CALL("broadcast", MPI_Ibcast(header, 2, MPI_INT64_T, kRoot, MPI_COMM_WORLD, &request));
  for (;;) {
    int done = 0;
    CTAB_MPI_CALL("broadcast", MPI_Test(&request, &done, MPI_STATUS_IGNORE));
    if (done) break;
    std::this_thread::sleep_for(kPollSleep);
  }
  bytes.resize(static_cast<size_t>(header[1]));
  for (int64_t off = 0; off < header[1]; off += kMpiChunkBytes) {
    const int n = static_cast<int>(std::min<int64_t>(kMpiChunkBytes, header[1] - off));
    CTAB_MPI_CALL("broadcast", MPI_Bcast(bytes.data() + off, n, MPI_BYTE, kRoot, MPI_COMM_WORLD));
  }
  if (header[0] != 0) return Status(static_cast<StatusCode>(header[0]), bytes);
  return bytes;
}

// The robot cells for every rank, computed once. Rank 0 computes them (with
// the build's threads) and broadcasts the file bytes (robot_cells_file.h);
// the other ranks parse them. Chosen over each rank computing a strided
// part and MPI_Allgatherv: the cells are then, by construction, the very
// bits RobotCells::ComputeAll returns (a strided part would need a second
// implementation of its loop, which could drift from it and break the
// byte-identity of MPI tables), and the wait is short: the cells are
// O(grid^3) work against the O(grid^6) sampling (about 1/5 of a
// two_delta_fine build on one thread, less at finer grids, and rank 0 uses
// all its cores for them). The broadcast carries 24 MB per robot at 32^3.
Result<PreparedRobotCells> ShareRobotCells(const CellConfig& config, const BuildOptions& options) {
  if (MpiSize() == 1) return PrepareRobotCells(config, options.swept, options.threads);
  std::optional<PreparedRobotCells> mine;
  Result<std::string> bytes = std::string();
  if (MpiRank() == kRoot) {
    mine = PrepareRobotCells(config, options.swept, options.threads);
    bytes = SerializeRobotCells(*mine);
  }
  bytes = BroadcastFromRoot(std::move(bytes));
  if (!bytes.ok()) return bytes.status();
  if (mine) return std::move(*mine);
  return ParseRobotCells(bytes->data(), bytes->size(), "robot cells from rank 0");
}

}  // namespace

Result<std::string> MpiBroadcast(Result<std::string> at_root) {
  return BroadcastFromRoot(std::move(at_root));
}

Result<std::string> MpiBroadcastFile(const std::string& path) {
  Result<std::string> bytes = std::string();
  if (MpiRank() == kRoot) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      bytes = Status::NotFound(path + ": cannot open file");
    } else {
      std::string text(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>{});
      if (in.bad()) {
        bytes = Status::IoError(path + ": read failed");
      } else {
        bytes = std::move(text);
      }
    }
  }
  return BroadcastFromRoot(std::move(bytes));
}

Result<std::vector<std::string>> RunMpiTasks(uint32_t task_count, const MpiTaskFn& compute,
                                             const MpiTaskOptions& options) {
  // Checked alike on every rank, so that all of them return.
  if (options.chunk_bytes < 1 || options.chunk_bytes > INT_MAX) {
    return Status::InvalidArgument("MPI: chunk_bytes must be in [1, INT_MAX]");
  }
  if (MpiRank() != kRoot) return RunWorker(compute, options.chunk_bytes);
  if (options.max_attempts < 1) return Status::InvalidArgument("MPI: max_attempts must be >= 1");
  Dispatcher dispatcher(task_count, compute, options);
  return dispatcher.Run();
}

Result<std::optional<TableContent>> MpiBuildTable(const CellConfig& config,
                                                  const BuildOptions& options, uint32_t shard_count,
                                                  ProgressSink* progress) {
  // Workers poll only the interrupt flag (mpirun turns Ctrl-C into SIGTERM
  // for every rank); rank 0's sink shows the progress.
  class InterruptSink final : public ProgressSink {
   public:
    void SetTotal(uint64_t) override {}
    void Add(uint64_t) override {}
    bool Cancelled() const override { return InterruptRequested(); }
  } worker_sink;
  ProgressSink* sink = MpiRank() == kRoot && progress != nullptr ? progress : &worker_sink;
  // Collective: every rank takes part (an error is the same on every rank,
  // since rank 0's status travels with the broadcast; a parse error on one
  // rank is reported by that rank, and main aborts).
  Result<PreparedRobotCells> cells = ShareRobotCells(config, options);
  if (!cells.ok()) return cells.status();
  // The shard-independent set-up (samplers, plan) once per rank, at its
  // first shard (a dispatching rank 0 never computes one), for all the
  // shards the rank computes (shard_computer.h).
  std::unique_ptr<ShardComputer> computer;
  const MpiTaskFn compute = [&](uint32_t k) -> Result<std::string> {
    if (!computer) {
      Result<std::unique_ptr<ShardComputer>> made =
          ShardComputer::Create(config, options, cells.value(), sink);
      if (!made.ok()) return made.status();
      computer = std::move(made).value();
    }
    // Rank 0 with N = 1 reports per shard through the dispatcher instead.
    return computer->Compute(ShardSpec{k, shard_count}, &worker_sink);
  };
  auto name = [shard_count](uint32_t k) {
    return "shard " + std::to_string(k) + "/" + std::to_string(shard_count);
  };
  MpiTaskOptions task_options;
  task_options.progress = sink;
  task_options.task_name = name;
  Result<std::vector<std::string>> shards = RunMpiTasks(shard_count, compute, task_options);
  if (!shards.ok()) return shards.status();
  if (MpiRank() != kRoot) return std::optional<TableContent>();
  std::vector<std::string> names;
  for (uint32_t k = 0; k < shard_count; ++k) names.push_back(name(k) + " (MPI)");
  Result<TableContent> table = MergeShards(std::move(shards).value(), names, progress);
  if (!table.ok()) return table.status();
  return std::optional<TableContent>(std::move(table).value());
}

}  // namespace ctab
