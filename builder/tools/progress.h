// Progress display and the build timeline of the ctab-build commands.
//
// ConsoleProgress is the ProgressSink the ctab-build commands hand to a
// build. It draws on stderr:
//   - on a terminal: one line, redrawn at most 10 times a second, with a
//     bar, percent, rate (work units/s and, when known, 6D cells/s) and ETA;
//   - otherwise (a pipe, a log file): a plain line every 5 s or every 10 %;
//   - nothing at all when quiet.
// Nothing is drawn before the build has run for a second, so short builds
// stay silent.
//
// Interruption (Ctrl-C) is builder/distribute/interrupt.h;
// ConsoleProgress::Cancelled() returns its flag.
#ifndef CTAB_BUILDER_TOOLS_PROGRESS_H_
#define CTAB_BUILDER_TOOLS_PROGRESS_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

#include "builder/distribute/interrupt.h"
#include "builder/shard/build_api.h"

namespace ctab {

// Build timeline, for measuring where a build's wall time goes: when the
// environment has CTAB_BUILD_TIMELINE=1, prints "timeline PID T EVENT" on
// stderr, T the wall clock in seconds (CLOCK_REALTIME, so the lines of a
// parent and its workers sort into one timeline). Otherwise does nothing
// (one cached getenv). Thread-safe (one fprintf per line).
void TimelineMark(const std::string& event);

// A ProgressSink that shows no progress and passes the build's phase marks
// to TimelineMark; cancelled by an interrupt.
class TimelineSink final : public ProgressSink {
 public:
  void SetTotal(uint64_t) override {}
  void Add(uint64_t) override {}
  bool Cancelled() const override { return InterruptRequested(); }
  void Mark(const std::string& event) override { TimelineMark(event); }
};

struct ProgressOptions {
  enum class Mode { kAuto, kTerminal, kPlain };
  bool quiet = false;
  Mode mode = Mode::kAuto;      // kAuto: kTerminal iff isatty(stderr)
  std::string label = "build";  // "build", "shard 3/8": names the work in lines
  // 6D cells the whole run covers; 0 = unknown (no cells/s shown). Work
  // units are spread over cells roughly evenly, so cells/s is shown as an
  // estimate (done fraction x cells / elapsed) until the end.
  double cells_total = 0;
  // Nothing is shown before this much time: builds under a second are silent.
  double start_after_s = 1.0;
  FILE* out = stderr;
};

// Thread-safe ProgressSink (Add from any thread). Owns one drawing thread
// that lives from construction to Finish() or destruction.
class ConsoleProgress final : public ProgressSink {
 public:
  explicit ConsoleProgress(ProgressOptions options);
  ~ConsoleProgress() override;  // stops drawing; prints nothing more
  ConsoleProgress(const ConsoleProgress&) = delete;
  ConsoleProgress& operator=(const ConsoleProgress&) = delete;

  void SetTotal(uint64_t units) override;  // may be called again (estimates)
  void Add(uint64_t units) override;
  bool Cancelled() const override { return InterruptRequested(); }
  void Mark(const std::string& event) override { TimelineMark(event); }

  // Stops drawing. If anything was shown, prints a last line: the final
  // figures when `completed`, else ends the terminal line. Idempotent.
  void Finish(bool completed);

  double ElapsedSeconds() const;

 private:
  using Clock = std::chrono::steady_clock;
  void DrawLoop();
  // Formats the current state; `final_line` for the closing summary.
  std::string Format(bool final_line) const;
  void Emit(const std::string& line, bool final_line);

  const ProgressOptions options_;
  const bool terminal_;
  const Clock::time_point start_;
  std::atomic<uint64_t> total_{0};
  std::atomic<uint64_t> done_{0};
  // When the first total arrived (ns since start_; -1 = not yet): rates and
  // ETA count from there, so the planning before it does not skew them.
  std::atomic<int64_t> work_start_ns_{-1};

  std::mutex mu_;  // guards the fields below and writing to options_.out
  std::condition_variable wake_;
  bool stop_ = false;
  bool shown_ = false;          // something was printed
  double last_plain_s_ = 0;     // time of the last plain line
  int last_plain_decile_ = -1;  // 10 % step of the last plain line
  std::thread drawer_;
};

}  // namespace ctab

#endif  // CTAB_BUILDER_TOOLS_PROGRESS_H_
