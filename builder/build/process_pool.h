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
// Not thread-safe: one RunProcessPool at a time per process (it reaps its
// children by pid, but a SIGCHLD handler elsewhere that reaps with -1
// would steal them).
#ifndef CTAB_BUILDER_BUILD_PROCESS_POOL_H_
#define CTAB_BUILDER_BUILD_PROCESS_POOL_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "builder/build/build_api.h"
#include "common/status.h"

namespace ctab {

// The fd number a worker finds its progress pipe on (the pool dup2s it
// there; the worker is told with its argv). 3 = the first after stdio.
inline constexpr int kWorkerProgressFd = 3;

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
  // Validates an output; an error counts as a failed attempt. May be empty.
  std::function<Status(uint32_t task, const std::string& bytes)> check_output;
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

// The worker side of the progress pipe: a ProgressSink writing text lines
// "total N" and "done N" (cumulative) to `fd`, at most 10 times a second.
// Cancelled() is InterruptRequested(). Thread-safe. Write errors (the parent
// went away) are ignored: the worker is killed by then anyway.
class PipeProgressSink final : public ProgressSink {
 public:
  explicit PipeProgressSink(int fd) : fd_(fd) {}
  ~PipeProgressSink() override { Flush(); }
  void SetTotal(uint64_t units) override;
  void Add(uint64_t units) override;
  bool Cancelled() const override;
  void Flush();  // writes the current count now

 private:
  void WriteLine(const char* key, uint64_t value);
  const int fd_;
  std::atomic<uint64_t> done_{0};
  std::atomic<int64_t> last_write_ns_{0};
  std::mutex write_mu_;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_BUILD_PROCESS_POOL_H_
