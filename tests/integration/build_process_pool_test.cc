// The worker process pool (builder/distribute/process_pool.h) on its own, with
// /bin/sh one-liners as workers, so each failure mode is produced exactly:
// a signal, a non-zero exit, no output, an output check_output refuses, a
// worker that fails once, and cancellation while workers run; the same for
// persistent (serve mode) workers, whose failures strike on a later task
// after earlier ones were finished, and the task lines they read.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "builder/distribute/process_pool.h"
#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

// A ProgressSink that records what the pool reports.
class RecordingSink final : public ProgressSink {
 public:
  void SetTotal(uint64_t units) override { total = units; }
  void Add(uint64_t units) override { done += units; }
  bool Cancelled() const override {
    return cancel_after_adds >= 0 && done.load() >= static_cast<uint64_t>(cancel_after_adds);
  }
  std::atomic<uint64_t> total{0};
  std::atomic<uint64_t> done{0};
  int64_t cancel_after_adds = -1;  // cancel once done reaches this; -1 never
};

class ProcessPoolTest : public ::testing::Test {
 protected:
  // Runs `script(task, attempt)` for each task under sh -c, with $OUT the
  // output path and fd 3 the progress pipe.
  Result<std::vector<std::string>> RunPool(
      uint32_t tasks, int max_running,
      std::function<std::string(uint32_t task, int attempt)> script,
      std::function<Status(uint32_t, const std::string&)> check = nullptr) {
    ProcessPoolOptions o;
    o.max_running = max_running;
    o.max_attempts = 3;
    o.work_dir = dir_.path();
    o.output_name = [](uint32_t k) { return "out-" + std::to_string(k); };
    o.task_name = [tasks](uint32_t k) {
      return "shard " + std::to_string(k) + "/" + std::to_string(tasks);
    };
    o.argv = [script](const WorkerLaunch& w) {
      return std::vector<std::string>{"/bin/sh", "-c",
                                      "OUT='" + w.output_path + "'; " + script(w.task, w.attempt)};
    };
    o.check_output = check;
    o.progress = &sink_;
    o.log = [this](const std::string& line) { log_.push_back(line); };
    return RunProcessPool(tasks, o);
  }

  // Serve mode: persistent sh workers running `body` for each task line,
  // with $K the task, $A the attempt, $OUT the output path, $N the worker's
  // number and fd 3 the progress pipe. `body` must end by reporting
  // ("echo finished $K >&3") unless it means to fail.
  Result<std::vector<std::string>> RunServePool(
      uint32_t tasks, int max_running, const std::string& body,
      std::function<Status(uint32_t, const std::string&)> check = nullptr) {
    ProcessPoolOptions o;
    o.max_running = max_running;
    o.max_attempts = 3;
    o.work_dir = dir_.path();
    o.output_name = [](uint32_t k) { return "out-" + std::to_string(k); };
    o.task_name = [tasks](uint32_t k) {
      return "shard " + std::to_string(k) + "/" + std::to_string(tasks);
    };
    o.serve_argv = [body](int n) {
      return std::vector<std::string>{
          "/bin/sh", "-c",
          "N=" + std::to_string(n) + "; while read -r K A OUT; do " + body + "; done"};
    };
    o.check_output = check;
    o.progress = &sink_;
    o.log = [this](const std::string& line) { log_.push_back(line); };
    return RunProcessPool(tasks, o);
  }

  TempDir dir_;
  RecordingSink sink_;
  std::vector<std::string> log_;
};

// What a good serve-mode task does: progress, the output "good", finished.
constexpr char kGoodTask[] =
    "echo 'total 10' >&3; printf good > \"$OUT\"; echo 'done 10' >&3; echo \"finished $K\" >&3";

Status CheckGood(uint32_t, const std::string& bytes) {
  return bytes == "good" ? Status::Ok() : Status::Corrupt("not good");
}

TEST_F(ProcessPoolTest, CollectsEveryOutputByTaskWithProgress) {
  auto r = RunPool(7, 3, [](uint32_t k, int) {
    return "echo 'total 10' >&3; printf 'task %s' " + std::to_string(k) +
           " > \"$OUT\"; echo 'done 10' >&3";
  });
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 7u);
  for (uint32_t k = 0; k < 7; ++k) EXPECT_EQ((*r)[k], "task " + std::to_string(k));
  EXPECT_EQ(sink_.done.load(), 70u);
  EXPECT_EQ(sink_.total.load(), 70u);
  EXPECT_TRUE(log_.empty());
}

struct FailureCase {
  const char* name;
  const char* failing_script;  // what task 1 does on its first attempt
  const char* expected;        // in the log line
};

TEST_F(ProcessPoolTest, EachKindOfFailureIsRetriedAndThenSucceeds) {
  const FailureCase kCases[] = {
      {"killed_by_signal", "kill -KILL $$", "killed by signal 9 (SIGKILL)"},
      {"terminated", "kill -TERM $$", "killed by signal 15 (SIGTERM)"},
      {"nonzero_exit", "exit 3", "exited with status 3"},
      {"no_output", "exit 0", "exited 0 but wrote no output"},
      {"refused_output", "printf bad > \"$OUT\"", "wrote an invalid output"},
  };
  for (const FailureCase& c : kCases) {
    SCOPED_TRACE(c.name);
    log_.clear();
    const std::string failing = c.failing_script;
    auto r = RunPool(
        3, 2,
        [failing](uint32_t k, int attempt) {
          if (k == 1 && attempt == 1) return failing;
          return std::string("printf good > \"$OUT\"");
        },
        [](uint32_t, const std::string& bytes) {
          return bytes == "good" ? Status::Ok() : Status::Corrupt("not good");
        });
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ((*r)[1], "good");
    ASSERT_EQ(log_.size(), 1u);
    EXPECT_NE(log_[0].find("shard 1/3"), std::string::npos) << log_[0];
    EXPECT_NE(log_[0].find(c.expected), std::string::npos) << log_[0];
    EXPECT_NE(log_[0].find("recomputing it (attempt 2 of 3)"), std::string::npos) << log_[0];
  }
}

TEST_F(ProcessPoolTest, ATaskThatAlwaysFailsEndsTheRunWithEveryAttemptListed) {
  auto r = RunPool(4, 2, [](uint32_t k, int) {
    return k == 2 ? std::string("exit 7") : std::string("sleep 0.05; printf x > \"$OUT\"");
  });
  ASSERT_FALSE(r.ok());
  const std::string m = r.status().message();
  EXPECT_NE(m.find("shard 2/4 failed 3 times"), std::string::npos) << m;
  for (const char* a : {"attempt 1:", "attempt 2:", "attempt 3:"}) {
    EXPECT_NE(m.find(a), std::string::npos) << m;
  }
  EXPECT_EQ(log_.size(), 2u);  // two retries announced, the third failure is the error
}

TEST_F(ProcessPoolTest, CancellationKillsRunningWorkersPromptly) {
  sink_.cancel_after_adds = 1;  // cancel as soon as some progress arrives
  const auto start = std::chrono::steady_clock::now();
  auto r = RunPool(4, 2, [](uint32_t, int) {
    // Each worker reports progress, then would run for 10 minutes.
    return std::string("echo 'total 5' >&3; echo 'done 1' >&3; exec sleep 600");
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  // Not a timing assertion on speed: 600 s sleepers must have been killed,
  // not waited for; any bound well under 600 s proves that.
  EXPECT_LT(seconds, 300);
}

TEST_F(ProcessPoolTest, AtMostMaxRunningWorkersAtOnce) {
  // Each worker records itself in a directory while it runs; the count of
  // simultaneous entries is the concurrency.
  const std::string live = dir_.File("live");
  auto r = RunPool(6, 2, [live](uint32_t k, int) {
    const std::string me = live + "/" + std::to_string(k);
    return "mkdir -p '" + live + "'; touch '" + me + "'; n=$(ls '" + live +
           "' | wc -l); sleep 0.2; rm '" + me + "'; printf %s $n > \"$OUT\"";
  });
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  for (const std::string& n : r.value()) EXPECT_LE(std::stoi(n), 2) << "more than 2 at once";
}

// Serve mode: few workers, many tasks each, every output collected by task.
TEST_F(ProcessPoolTest, ServeModeWorkersComputeManyTasksEach) {
  auto r = RunServePool(9, 2,
                        "echo 'total 10' >&3; printf 'task %s by %s' $K $N > \"$OUT\"; "
                        "echo 'done 10' >&3; echo \"finished $K\" >&3");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 9u);
  std::set<std::string> workers;
  for (uint32_t k = 0; k < 9; ++k) {
    const std::string prefix = "task " + std::to_string(k) + " by ";
    ASSERT_EQ((*r)[k].rfind(prefix, 0), 0u) << (*r)[k];
    workers.insert((*r)[k].substr(prefix.size()));
  }
  // No failure: only the first two workers ever started, and they did all.
  EXPECT_LE(workers.size(), 2u);
  EXPECT_TRUE(workers.count("0") == 1 && workers.count("2") == 0);
  EXPECT_EQ(sink_.done.load(), 90u);
  EXPECT_EQ(sink_.total.load(), 90u);
  EXPECT_TRUE(log_.empty());
}

struct ServeFailureCase {
  const char* name;
  // What the worker does when given task 1 on attempt 1 (one worker, so
  // task 1 is its second task: it finished task 0 before).
  const char* failing_body;
  const char* expected;  // in the one log line
};

TEST_F(ProcessPoolTest, ServeModeFailuresOnAWorkersSecondTaskAreRetried) {
  const ServeFailureCase kCases[] = {
      {"killed_on_its_second_task", "kill -KILL $$", "killed by signal 9 (SIGKILL)"},
      {"nonzero_exit", "exit 3", "exited with status 3"},
      {"exit0_without_output", "exit 0", "exited 0 but wrote no output"},
      {"reported_finished_without_output", "echo \"finished $K\" >&3",
       "reported its task finished but wrote no output"},
      {"refused_output", "printf bad > \"$OUT\"; echo \"finished $K\" >&3",
       "wrote an invalid output"},
      {"reported_another_task", "echo 'finished 2' >&3; exec sleep 600",
       "killed by signal 9 (SIGKILL)"},
  };
  for (const ServeFailureCase& c : kCases) {
    SCOPED_TRACE(c.name);
    log_.clear();
    const std::string body = std::string("if [ $K = 1 ] && [ $A = 1 ]; then ") + c.failing_body +
                             "; else " + kGoodTask + "; fi";
    auto r = RunServePool(3, 1, body, CheckGood);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    for (const std::string& out : r.value()) EXPECT_EQ(out, "good");
    // Exactly one failure, of task 1: task 0, finished by the same worker
    // before, is kept, not recomputed.
    std::string failures;
    for (const std::string& line : log_) {
      if (line.find("recomputing") != std::string::npos) failures += line + "\n";
    }
    EXPECT_EQ(std::count(failures.begin(), failures.end(), '\n'), 1) << failures;
    EXPECT_NE(failures.find("shard 1/3"), std::string::npos) << failures;
    EXPECT_NE(failures.find(c.expected), std::string::npos) << failures;
    EXPECT_NE(failures.find("recomputing it (attempt 2 of 3)"), std::string::npos) << failures;
  }
}

// A worker killed right after reporting a task finished (it may or may not
// have been handed its next task): the finished output is kept, the run
// completes, and nothing but the possibly handed-out task is recomputed.
TEST_F(ProcessPoolTest, ServeModeWorkerKilledAfterFinishingATaskKeepsIt) {
  const std::string body = std::string(kGoodTask) + "; if [ $K = 0 ]; then kill -KILL $$; fi";
  auto r = RunServePool(3, 1, body, CheckGood);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  for (const std::string& out : r.value()) EXPECT_EQ(out, "good");
  for (const std::string& line : log_) {
    EXPECT_EQ(line.find("shard 0/3"), std::string::npos) << "finished task recomputed: " << line;
  }
  EXPECT_LE(log_.size(), 1u);
}

TEST_F(ProcessPoolTest, ServeModeTaskThatAlwaysFailsEndsTheRunWithEveryAttemptListed) {
  auto r =
      RunServePool(4, 2, std::string("if [ $K = 2 ]; then exit 7; else ") + kGoodTask + "; fi");
  ASSERT_FALSE(r.ok());
  const std::string m = r.status().message();
  EXPECT_NE(m.find("shard 2/4 failed 3 times"), std::string::npos) << m;
  for (const char* a : {"attempt 1:", "attempt 2:", "attempt 3:"}) {
    EXPECT_NE(m.find(a), std::string::npos) << m;
  }
}

TEST_F(ProcessPoolTest, ServeModeCancellationKillsRunningWorkersPromptly) {
  sink_.cancel_after_adds = 1;
  const auto start = std::chrono::steady_clock::now();
  auto r = RunServePool(4, 2, "echo 'total 5' >&3; echo 'done 1' >&3; exec sleep 600");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  // Not a speed bound: 600 s sleepers were killed, not waited for.
  EXPECT_LT(seconds, 300);
}

// The worker side of the protocol: the lines the pool sends parse back.
TEST(ServedTaskTest, ReadsTaskLinesUntilEndOfFile) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const std::string lines = "3 1 /tmp/a b/out-3\n12 2 /x\n";
  ASSERT_EQ(write(fds[1], lines.data(), lines.size()), static_cast<ssize_t>(lines.size()));
  close(fds[1]);
  Result<std::optional<WorkerLaunch>> a = ReadServedTask(fds[0]);
  ASSERT_TRUE(a.ok() && a->has_value()) << a.status().ToString();
  EXPECT_EQ((*a)->task, 3u);
  EXPECT_EQ((*a)->attempt, 1);
  EXPECT_EQ((*a)->output_path, "/tmp/a b/out-3");
  Result<std::optional<WorkerLaunch>> b = ReadServedTask(fds[0]);
  ASSERT_TRUE(b.ok() && b->has_value()) << b.status().ToString();
  EXPECT_EQ((*b)->task, 12u);
  EXPECT_EQ((*b)->attempt, 2);
  EXPECT_EQ((*b)->output_path, "/x");
  Result<std::optional<WorkerLaunch>> end = ReadServedTask(fds[0]);
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
  close(fds[0]);
}

TEST(ServedTaskTest, MalformedLinesAreRefused) {
  const char* kBad[] = {"x 1 /p\n", "3 0 /p\n", "3 1\n", "3 1 /unfinished"};
  for (const char* text : kBad) {
    SCOPED_TRACE(text);
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const std::string line = text;
    ASSERT_EQ(write(fds[1], line.data(), line.size()), static_cast<ssize_t>(line.size()));
    close(fds[1]);
    Result<std::optional<WorkerLaunch>> r = ReadServedTask(fds[0]);
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kCorrupt);
    close(fds[0]);
  }
}

}  // namespace
}  // namespace ctab::testing
