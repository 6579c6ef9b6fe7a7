// Runs a set of tasks as worker processes on this machine and collects the
// bytes each writes, recomputing the tasks of workers that die.
//
// `ctab-build build --processes P` uses it with one task per shard: each
// worker is `/proc/self/exe shard CONFIG --shard K/S -o FILE ...`. The pool
// itself knows nothing of shards: it runs the argv the caller builds for
// (task, attempt), at most `max_running` at once, handing the next task to
// the next free slot (dynamic, so uneven tasks balance), and checks each
// output. A worker has failed when it is killed by a signal, exits non-zero,
// or exits 0 without a valid output (missing, or refused by check_output);
// its task is then run again, up to `max_attempts` attempts in all, after
// which the whole run fails with an error naming the task and every failure.
//
// Workers report progress on a pipe (PipeProgressSink below writes what the
// pool reads); the pool sums it into `progress`, whose Cancelled() it polls:
// on cancellation, or on a failure, every running worker is killed (SIGKILL)
// and reaped before the call returns. Workers get PR_SET_PDEATHSIG, so they
// also die if this process is killed outright.
//
// Persistent workers (serve mode, `serve_argv` set): instead of one process
// per task, the pool starts at most `max_running` long-lived workers and
// hands each its tasks one at a time, so a worker pays its set-up (for
// `ctab-build shard --serve`: reading the robot cells, the samplers, the
// plan) once for all its tasks. Hand-out stays dynamic: a worker gets its
// next task when it reports the last one finished. The protocol:
//   - pool -> worker, on the worker's stdin (kWorkerTaskFd; a socket): one
//     line per task, "K A PATH\n": task K, attempt A (1-based), the output
//     path (ReadServedTask parses it);
//   - worker -> pool, on the progress pipe: "total N" / "done N" lines for
//     the current task (PipeProgressSink, one per task), then "finished K"
//     once PATH is complete (ReportTaskFinished); then it reads its next line;
//   - end of stdin: no more tasks, the worker exits 0.
// The faults of the one-process-per-task mode are caught the same way, per
// task: a worker that dies or exits while it holds a task (killed, non-zero
// exit, or exit 0 before reporting it finished: "no output") fails that
// attempt, and a task reported finished whose output is missing or refused
// by check_output fails too; the task is recomputed (by another worker or a
// newly started one) up to `max_attempts`. Outputs of tasks a worker
// finished before it died are kept. Workers left idle wait until every task
// is done (a failed task may need one), then get end of stdin and are reaped.
//
// Not thread-safe: one RunProcessPool at a time per process (it reaps its
// children by pid, but a SIGCHLD handler elsewhere that reaps with -1
// would steal them).
#ifndef CTAB_BUILDER_DISTRIBUTE_PROCESS_POOL_H_
#define CTAB_BUILDER_DISTRIBUTE_PROCESS_POOL_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "common/status.h"

namespace ctab {

// The fd number a worker finds its progress pipe on (the pool dup2s it
// there; the worker is told with its argv). 3 = the first after stdio.
inline constexpr int kWorkerProgressFd = 3;
// The fd a persistent worker reads its tasks on: its stdin.
inline constexpr int kWorkerTaskFd = 0;

struct WorkerLaunch {
  uint32_t task = 0;
  int attempt = 1;          // 1-based
  std::string output_path;  // where the worker must write its bytes
};

struct ProcessPoolOptions {
  int max_running = 1;   // P >= 1
  int max_attempts = 3;  // per task, >= 1; 3 = survives two deaths of one task
  std::string work_dir;  // existing directory for the outputs
  // File name (in work_dir) of task k's output.
  std::function<std::string(uint32_t task)> output_name;
  // argv of the worker (argv[0] is the executable's path, run as is).
  std::function<std::vector<std::string>(const WorkerLaunch&)> argv;
  // Serve mode (see above) when set: argv of persistent worker number n
  // (0, 1, ... in start order; a replacement for a dead one gets the next
  // number); `argv` is then unused.
  std::function<std::vector<std::string>(int n)> serve_argv;
  // Validates an output; an error counts as a failed attempt. May be empty.
  std::function<Status(uint32_t task, const std::string& bytes)> check_output;
  // False: the accepted outputs are not kept (the returned strings are
  // empty), for a caller whose check_output keeps what it needs.
  bool keep_outputs = true;
  // Names task k in messages, e.g. "shard 3/8". Empty: "task k".
  std::function<std::string(uint32_t task)> task_name;
  ProgressSink* progress = nullptr;  // may be null
  // Receives one line per failure and retry. Empty: printed on stderr.
  std::function<void(const std::string&)> log;
};

// Runs tasks 0 .. task_count-1 and returns their outputs, indexed by task.
// Output files are left in work_dir (the caller owns the directory).
// Errors: kCancelled when progress->Cancelled(); kInternal if a task failed
// max_attempts times (the message lists each failure); kIoError if a worker
// cannot be started.
Result<std::vector<std::string>> RunProcessPool(uint32_t task_count,
                                                const ProcessPoolOptions& options);

// The worker side of serve mode. ReadServedTask blocks for the next task
// line on `fd`: the task, or nullopt at end of file (no more tasks);
// kCorrupt for a malformed line, kIoError for a read error.
// ReportTaskFinished writes "finished K" on the progress pipe `fd` (errors
// ignored, as PipeProgressSink's).
Result<std::optional<WorkerLaunch>> ReadServedTask(int fd);
void ReportTaskFinished(int fd, uint32_t task);

// Writes a worker's output (either mode) with WriteFileAtomically
// (common/atomic_file.h), so the pool never reads a partial file; no
// fsync: the pool reads the file back from the page cache at once, and the
// work directory does not outlive a machine crash's build anyway.
Status WriteWorkerOutput(const std::string& path, const std::string& bytes);

// The worker side of the progress pipe: a ProgressSink writing text lines
// "total N" and "done N" (cumulative) to `fd`, at most 10 times a second.
// Cancelled() is InterruptRequested(). Thread-safe. Write errors (the parent
// went away) are ignored: the worker is killed by then anyway.
class PipeProgressSink final : public ProgressSink {
 public:
  // `mark` (may be null) receives the build's phase marks (Mark), e.g. the
  // console's timeline printer: the pipe carries only counts.
  using MarkFunction = void (*)(const std::string& event);
  explicit PipeProgressSink(int fd, MarkFunction mark = nullptr) : fd_(fd), mark_(mark) {}
  ~PipeProgressSink() override { Flush(); }
  void SetTotal(uint64_t units) override;
  void Add(uint64_t units) override;
  bool Cancelled() const override;
  void Mark(const std::string& event) override {
    if (mark_ != nullptr) mark_(event);
  }
  void Flush();  // writes the current count now

 private:
  void WriteLine(const char* key, uint64_t value);
  const int fd_;
  const MarkFunction mark_;
  std::atomic<uint64_t> done_{0};
  std::atomic<int64_t> last_write_ns_{0};
  std::mutex write_mu_;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_DISTRIBUTE_PROCESS_POOL_H_
