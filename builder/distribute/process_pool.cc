#include "builder/distribute/process_pool.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <deque>

#include "builder/distribute/interrupt.h"
#include "common/atomic_file.h"

namespace ctab {
namespace {

// How long the pool sleeps in poll() between checks of its workers and of
// Cancelled(): short enough that Ctrl-C feels immediate, long enough to cost
// nothing.
constexpr int kPollMs = 100;

// Progress lines are written at most this often by a worker.
constexpr int64_t kPipeWriteIntervalNs = 100'000'000;

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string DescribeExit(int status) {
  char buf[96];
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const char* name = sigabbrev_np(sig);
    std::snprintf(buf, sizeof buf, "killed by signal %d (SIG%s)", sig, name ? name : "?");
  } else if (WIFEXITED(status)) {
    std::snprintf(buf, sizeof buf, "exited with status %d", WEXITSTATUS(status));
  } else {
    std::snprintf(buf, sizeof buf, "ended with wait status %#x", status);
  }
  return buf;
}

// One read(2) loop into a string sized by fstat (shard files are megabytes;
// a stream iterator copies them a byte at a time).
Result<std::string> ReadWholeFile(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return Status::NotFound(path + ": no such file");
    return Status::IoError(path + ": cannot open: " + std::strerror(errno));
  }
  struct stat st;
  if (fstat(fd, &st) != 0) {
    const int e = errno;
    close(fd);
    return Status::IoError(path + ": stat: " + std::strerror(e));
  }
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // error, or the file shrank: the size check below
    done += static_cast<size_t>(n);
  }
  close(fd);
  if (done != bytes.size()) return Status::IoError(path + ": read failed");
  return bytes;
}

struct Worker {
  pid_t pid = -1;
  int serial = 0;     // serve mode: the n of serve_argv(n)
  bool busy = false;  // holds a task (always, in one-process-per-task mode)
  uint32_t task = 0;
  int attempt = 1;
  int read_fd = -1;
  int task_fd = -1;         // serve mode: the socket its tasks go to; -1 once closed
  std::string line_buffer;  // bytes of an unfinished line
  uint64_t total = 0;       // last "total" it reported (for the current task)
  uint64_t done = 0;        // last "done" it reported (for the current task)
  // Serve mode: the task ids it reported finished, not yet judged.
  std::vector<uint64_t> finished;
};

// Parses complete "total N" / "done N" / "finished K" lines; anything else
// is ignored (progress is advisory, never a reason to fail).
void ParseProgress(Worker* w) {
  size_t start = 0;
  for (size_t nl; (nl = w->line_buffer.find('\n', start)) != std::string::npos; start = nl + 1) {
    const std::string line = w->line_buffer.substr(start, nl - start);
    unsigned long long v = 0;
    char key[12] = {0};
    if (std::sscanf(line.c_str(), "%11s %llu", key, &v) != 2) continue;
    if (std::strcmp(key, "total") == 0) w->total = v;
    if (std::strcmp(key, "done") == 0) w->done = v;
    if (std::strcmp(key, "finished") == 0) w->finished.push_back(v);
  }
  w->line_buffer.erase(0, start);
}

// Reads what the worker wrote; returns false at end of file.
bool DrainPipe(Worker* w) {
  char buf[4096];
  for (;;) {
    const ssize_t n = read(w->read_fd, buf, sizeof buf);
    if (n > 0) {
      w->line_buffer.append(buf, static_cast<size_t>(n));
      continue;
    }
    ParseProgress(w);
    if (n == 0) return false;
    return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
  }
}

// How long idle persistent workers get to exit after their end of stdin
// before they are killed: they only free their memory, which takes
// milliseconds; a worker still there after this is stuck.
constexpr int64_t kRetireGraceNs = 5'000'000'000;

class Pool {
 public:
  Pool(uint32_t task_count, const ProcessPoolOptions& options)
      : n_(task_count),
        options_(options),
        serve_(static_cast<bool>(options.serve_argv)),
        attempts_(task_count, 0),
        failures_(task_count),
        outputs_(task_count),
        finished_done_(task_count, 0),
        known_total_(task_count, 0) {
    for (uint32_t k = 0; k < n_; ++k) pending_.push_back(k);
  }
  ~Pool() { KillAll(); }

  Result<std::vector<std::string>> Run() {
    while (finished_ < n_) {
      if (options_.progress != nullptr && options_.progress->Cancelled()) {
        KillAll();
        return Status::Cancelled("build cancelled; workers stopped");
      }
      // Idle workers first: they have paid their set-up already.
      if (serve_) CTAB_RETURN_IF_ERROR(AssignIdle());
      while (static_cast<int>(running_.size()) < options_.max_running && !pending_.empty()) {
        const uint32_t task = pending_.front();
        pending_.pop_front();
        CTAB_RETURN_IF_ERROR(Launch(task));
      }
      WaitForActivity();
      if (serve_) {
        for (Worker& w : running_) JudgeFinished(&w, /*reaped=*/false);
        // The workers that just finished get their next task before their
        // outputs are read and checked, so they do not wait for that.
        CTAB_RETURN_IF_ERROR(AssignIdle());
        Status s = CollectFinished();
        if (!s.ok()) {
          KillAll();
          return s;
        }
      }
      for (size_t i = 0; i < running_.size();) {
        Worker& w = running_[i];
        int status = 0;
        const pid_t r = waitpid(w.pid, &status, WNOHANG);
        if (r == 0) {
          ++i;
          continue;
        }
        // Reaped (or lost: r < 0 means it is not our child any more, which
        // only a foreign reaper can cause; treat it as a failed attempt).
        DrainPipe(&w);  // its last lines
        if (serve_) JudgeFinished(&w, /*reaped=*/true);
        Status s = serve_ ? CollectFinished() : Status::Ok();
        close(w.read_fd);
        if (w.task_fd >= 0) close(w.task_fd);
        Worker ended = std::move(w);
        running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(i));
        if (s.ok() && ended.busy) s = Ended(ended, r < 0 ? -1 : status);
        if (!s.ok()) {
          KillAll();
          return s;
        }
      }
      ReportProgress();
    }
    ReportProgress();
    RetireAll();
    return std::move(outputs_);
  }

 private:
  std::string Name(uint32_t task) const {
    if (options_.task_name) return options_.task_name(task);
    return "task " + std::to_string(task);
  }

  void Log(const std::string& line) const {
    if (options_.log) {
      options_.log(line);
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
  }

  std::string OutputPath(uint32_t task) const {
    const std::string name =
        options_.output_name ? options_.output_name(task) : "task-" + std::to_string(task);
    return options_.work_dir + "/" + name;
  }

  // Starts a worker: for `task` (one-process-per-task mode), or a
  // persistent worker that is handed `task` at once (serve mode).
  Status Launch(uint32_t task) {
    Worker w;
    std::vector<std::string> args;
    if (serve_) {
      w.serial = serials_++;
      args = options_.serve_argv(w.serial);
    } else {
      w.busy = true;
      w.task = task;
      w.attempt = ++attempts_[task];
      WorkerLaunch launch{task, w.attempt, OutputPath(task)};
      // A previous attempt may have left its file; only this attempt's counts.
      unlink(launch.output_path.c_str());
      args = options_.argv(launch);
    }
    if (args.empty()) return Status::Internal("process pool: empty worker argv");
    // Everything the child needs is prepared before fork(): between fork
    // and exec only async-signal-safe calls are allowed (the parent has
    // other threads, e.g. the progress display).
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) {
      return Status::IoError(std::string("process pool: pipe: ") + std::strerror(errno));
    }
    // Serve mode: the task channel. A socket rather than a pipe so that the
    // pool can send with MSG_NOSIGNAL: a worker that died must not take the
    // pool down with SIGPIPE (its death is judged when it is reaped).
    int task_fds[2] = {-1, -1};
    if (serve_ && socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, task_fds) != 0) {
      const int e = errno;
      close(fds[0]);
      close(fds[1]);
      return Status::IoError(std::string("process pool: socketpair: ") + std::strerror(e));
    }
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) {
      const int e = errno;
      close(fds[0]);
      close(fds[1]);
      if (serve_) {
        close(task_fds[0]);
        close(task_fds[1]);
      }
      return Status::IoError(std::string("process pool: fork: ") + std::strerror(e));
    }
    if (pid == 0) {
      // Child. Die with the parent, whatever kills it.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      if (task_fds[1] >= 0) {
        // The task socket becomes stdin (the copy has no FD_CLOEXEC). Done
        // first: the socket's number may be kWorkerProgressFd.
        if (task_fds[1] == kWorkerTaskFd) {
          fcntl(task_fds[1], F_SETFD, 0);
        } else {
          dup2(task_fds[1], kWorkerTaskFd);
        }
      }
      if (fds[1] == kWorkerProgressFd) {
        fcntl(fds[1], F_SETFD, 0);  // keep it across exec
      } else {
        dup2(fds[1], kWorkerProgressFd);  // the copy has no FD_CLOEXEC
      }
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      execv(argv[0], argv.data());
      static const char kMsg[] = "ctab-build: cannot exec worker\n";
      ssize_t ignored = write(STDERR_FILENO, kMsg, sizeof kMsg - 1);
      (void)ignored;
      _exit(127);
    }
    close(fds[1]);
    fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
    w.pid = pid;
    w.read_fd = fds[0];
    if (serve_) {
      close(task_fds[1]);
      w.task_fd = task_fds[0];
    }
    running_.push_back(std::move(w));
    if (serve_) return Assign(&running_.back(), task);
    return Status::Ok();
  }

  // Serve mode: hands the pending tasks to the idle workers, first in line
  // first.
  Status AssignIdle() {
    for (Worker& w : running_) {
      if (pending_.empty()) break;
      if (w.busy || w.task_fd < 0) continue;
      const uint32_t task = pending_.front();
      pending_.pop_front();
      CTAB_RETURN_IF_ERROR(Assign(&w, task));
    }
    return Status::Ok();
  }

  // Serve mode: hands `task` to idle worker `w`.
  Status Assign(Worker* w, uint32_t task) {
    const std::string path = OutputPath(task);
    if (path.find('\n') != std::string::npos) {
      return Status::InvalidArgument("process pool: output path with a newline: " + path);
    }
    w->busy = true;
    w->task = task;
    w->attempt = ++attempts_[task];
    w->total = 0;
    w->done = 0;
    // A previous attempt may have left its file; only this attempt's counts.
    unlink(path.c_str());
    const std::string line =
        std::to_string(task) + " " + std::to_string(w->attempt) + " " + path + "\n";
    // An empty socket takes a line this short at once. A failed send means
    // the worker is gone: it is reaped and judged (holding this task) next.
    ssize_t ignored = send(w->task_fd, line.data(), line.size(), MSG_NOSIGNAL);
    (void)ignored;
    return Status::Ok();
  }

  void WaitForActivity() {
    std::vector<pollfd> pfds;
    for (const Worker& w : running_) pfds.push_back({w.read_fd, POLLIN, 0});
    // A worker that exits closes its pipe (POLLHUP), which wakes us too.
    poll(pfds.data(), pfds.size(), kPollMs);
    for (Worker& w : running_) DrainPipe(&w);
  }

  // Serve mode: takes the tasks `w` reported finished off it (it is idle
  // again) into collect_, for CollectFinished. `reaped`: w has exited (and
  // its pid may be reused: it is not signalled).
  void JudgeFinished(Worker* w, bool reaped) {
    std::vector<uint64_t> reported;
    reported.swap(w->finished);
    for (uint64_t k : reported) {
      if (!w->busy || k != w->task) {
        // A worker that reports a task it does not hold is broken: stop it
        // (when reaped, the task it holds, if any, fails with this death).
        Log("ctab-build: worker pid " + std::to_string(w->pid) + " reported task " +
            std::to_string(k) + " finished, which it was not given; stopping it");
        if (!reaped) kill(w->pid, SIGKILL);
        return;
      }
      w->busy = false;
      collect_.push_back(*w);  // a snapshot: pid, task, attempt, counts
    }
  }

  // Serve mode: reads and checks the outputs of the tasks in collect_. An
  // error only when a task is out of attempts.
  Status CollectFinished() {
    std::vector<Worker> finished;
    finished.swap(collect_);
    for (const Worker& w : finished) CTAB_RETURN_IF_ERROR(Collect(w));
    return Status::Ok();
  }

  // An attempt whose worker reported success (exit 0, or "finished"):
  // reads and checks the output; an error only when out of attempts.
  Status Collect(const Worker& w) {
    const std::string path = OutputPath(w.task);
    std::string failure;
    Result<std::string> bytes = ReadWholeFile(path);
    if (!bytes.ok()) {
      failure = "worker pid " + std::to_string(w.pid) +
                (serve_ ? " reported its task finished" : " exited 0") + " but wrote no output (" +
                bytes.status().message() + ")";
    } else {
      Status check =
          options_.check_output ? options_.check_output(w.task, bytes.value()) : Status::Ok();
      if (check.ok()) {
        if (options_.keep_outputs) outputs_[w.task] = std::move(bytes).value();
        finished_done_[w.task] = std::max(w.done, w.total);
        if (w.total > 0) known_total_[w.task] = w.total;
        ++finished_;
        return Status::Ok();
      }
      failure =
          "worker pid " + std::to_string(w.pid) + " wrote an invalid output: " + check.ToString();
    }
    return Failed(w, failure);
  }

  // Judges the end of a worker that held a task.
  Status Ended(const Worker& w, int wait_status) {
    const std::string who = "worker pid " + std::to_string(w.pid);
    if (wait_status < 0) return Failed(w, who + " vanished (reaped elsewhere)");
    if (!(WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0)) {
      return Failed(w, who + " " + DescribeExit(wait_status));
    }
    if (serve_) {
      return Failed(w, who + " exited 0 but wrote no output (it never reported " + Name(w.task) +
                           " finished)");
    }
    return Collect(w);
  }

  // Records a failed attempt of w.task; requeues it, or, out of attempts,
  // returns the error naming every failure.
  Status Failed(const Worker& w, const std::string& failure) {
    // The work this attempt did is lost; it stays counted as done and the
    // estimated total grows by as much, so the percentage does not jump back.
    wasted_ += w.done;
    if (w.total > 0) known_total_[w.task] = w.total;
    failures_[w.task].push_back("attempt " + std::to_string(w.attempt) + ": " + failure);
    if (w.attempt < options_.max_attempts) {
      Log("ctab-build: " + Name(w.task) + ": " + failure + "; recomputing it (attempt " +
          std::to_string(w.attempt + 1) + " of " + std::to_string(options_.max_attempts) + ")");
      pending_.push_front(w.task);  // first in line: it holds up the merge
      return Status::Ok();
    }
    std::string message =
        Name(w.task) + " failed " + std::to_string(w.attempt) + " times, giving up:";
    for (const std::string& f : failures_[w.task]) message += "\n  " + f;
    return Status::Internal(message);
  }

  void ReportProgress() {
    if (options_.progress == nullptr) return;
    uint64_t done = wasted_;
    uint64_t known = 0;
    uint32_t known_count = 0;
    for (uint32_t k = 0; k < n_; ++k) {
      done += finished_done_[k];
      if (known_total_[k] > 0) {
        known += known_total_[k];
        ++known_count;
      }
    }
    for (const Worker& w : running_) {
      if (!w.busy) continue;
      done += w.done;
      if (w.total > 0 && known_total_[w.task] == 0) {
        known += w.total;
        ++known_count;
      }
    }
    // Shards are balanced by estimated work, so the tasks not yet started
    // are estimated at the mean of those whose totals are known.
    if (known_count > 0) {
      const uint64_t estimate = known + (n_ - known_count) * (known / known_count) + wasted_;
      options_.progress->SetTotal(std::max(estimate, done));
    }
    if (done > reported_done_) {
      options_.progress->Add(done - reported_done_);
      reported_done_ = done;
    }
  }

  // Every task is done: persistent workers get end of stdin and exit; any
  // still there after kRetireGraceNs are killed. Their exit status does not
  // matter any more (they hold no task).
  void RetireAll() {
    for (Worker& w : running_) {
      if (w.task_fd >= 0) close(w.task_fd);
      w.task_fd = -1;
    }
    const int64_t deadline = NowNs() + kRetireGraceNs;
    while (!running_.empty() && NowNs() < deadline) {
      for (size_t i = 0; i < running_.size();) {
        int status;
        if (waitpid(running_[i].pid, &status, WNOHANG) == 0) {
          ++i;
          continue;
        }
        close(running_[i].read_fd);
        running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(i));
      }
      if (!running_.empty()) WaitForActivity();  // wakes on their pipes closing
    }
    KillAll();
  }

  void KillAll() {
    for (Worker& w : running_) kill(w.pid, SIGKILL);
    for (Worker& w : running_) {
      int status;
      while (waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
      }
      close(w.read_fd);
      if (w.task_fd >= 0) close(w.task_fd);
    }
    running_.clear();
  }

  const uint32_t n_;
  const ProcessPoolOptions& options_;
  const bool serve_;
  std::deque<uint32_t> pending_;
  std::vector<Worker> running_;
  std::vector<Worker> collect_;  // serve mode: finished attempts to check
  std::vector<int> attempts_;
  std::vector<std::vector<std::string>> failures_;
  std::vector<std::string> outputs_;
  std::vector<uint64_t> finished_done_;
  std::vector<uint64_t> known_total_;
  uint32_t finished_ = 0;
  int serials_ = 0;
  uint64_t wasted_ = 0;
  uint64_t reported_done_ = 0;
};

}  // namespace

Result<std::vector<std::string>> RunProcessPool(uint32_t task_count,
                                                const ProcessPoolOptions& options) {
  if (options.max_running < 1 || options.max_attempts < 1 ||
      !(options.argv || options.serve_argv)) {
    return Status::InvalidArgument(
        "process pool: need max_running >= 1, max_attempts >= 1 and an argv builder");
  }
  Pool pool(task_count, options);
  return pool.Run();
}

Result<std::optional<WorkerLaunch>> ReadServedTask(int fd) {
  // Byte by byte: a task line is short and comes once per task, and reading
  // no further than the newline leaves the next line for the next call.
  std::string line;
  for (;;) {
    char c;
    const ssize_t n = read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Status::IoError(std::string("task channel: read: ") + std::strerror(errno));
    if (n == 0) {
      if (line.empty()) return std::optional<WorkerLaunch>();
      return Status::Corrupt("task channel: unfinished task line '" + line + "'");
    }
    if (c == '\n') break;
    // A task line is two numbers and a path: PATH_MAX bounds it.
    if (line.size() > 8192) return Status::Corrupt("task channel: task line too long");
    line.push_back(c);
  }
  unsigned long task = 0, attempt = 0;
  int path_at = -1;
  if (std::sscanf(line.c_str(), "%lu %lu %n", &task, &attempt, &path_at) != 2 || path_at < 0 ||
      static_cast<size_t>(path_at) >= line.size() || task > UINT32_MAX || attempt < 1 ||
      attempt > (1u << 30)) {
    return Status::Corrupt("task channel: malformed task line '" + line + "'");
  }
  WorkerLaunch launch;
  launch.task = static_cast<uint32_t>(task);
  launch.attempt = static_cast<int>(attempt);
  launch.output_path = line.substr(static_cast<size_t>(path_at));
  return std::optional<WorkerLaunch>(std::move(launch));
}

Status WriteWorkerOutput(const std::string& path, const std::string& bytes) {
  return WriteFileAtomically(path, bytes, FileSync::kNoSync);
}

void ReportTaskFinished(int fd, uint32_t task) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "finished %u\n", task);
  ssize_t ignored = write(fd, buf, static_cast<size_t>(n));
  (void)ignored;
}

void PipeProgressSink::WriteLine(const char* key, uint64_t value) {
  char buf[48];
  const int n =
      std::snprintf(buf, sizeof buf, "%s %llu\n", key, static_cast<unsigned long long>(value));
  // One write of < PIPE_BUF bytes is atomic; a failed write is ignored
  // (see the header).
  ssize_t ignored = write(fd_, buf, static_cast<size_t>(n));
  (void)ignored;
}

void PipeProgressSink::SetTotal(uint64_t units) {
  std::lock_guard<std::mutex> lock(write_mu_);
  WriteLine("total", units);
}

void PipeProgressSink::Add(uint64_t units) {
  done_.fetch_add(units);
  const int64_t now = NowNs();
  int64_t last = last_write_ns_.load();
  if (now - last < kPipeWriteIntervalNs) return;
  if (!last_write_ns_.compare_exchange_strong(last, now)) return;  // another thread writes
  Flush();
}

bool PipeProgressSink::Cancelled() const { return InterruptRequested(); }

void PipeProgressSink::Flush() {
  std::lock_guard<std::mutex> lock(write_mu_);
  WriteLine("done", done_.load());
}

}  // namespace ctab
