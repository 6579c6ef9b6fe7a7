// Progress and interruption: the progress display
// (ConsoleProgress) on its own, then the real command: plain lines when
// stderr is not a terminal, nothing with --quiet, and Ctrl-C (SIGINT) that
// stops a long build with exit 130, no table and no leftovers.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "builder/tools/progress.h"
#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

// ---- ConsoleProgress on its own, drawing into a temporary file ----------

class ProgressFile {
 public:
  ProgressFile() : file_(std::tmpfile()) {}
  ~ProgressFile() { std::fclose(file_); }
  FILE* get() const { return file_; }
  std::string Text() const {
    std::fflush(file_);
    std::string text;
    std::rewind(file_);
    for (int c; (c = std::fgetc(file_)) != EOF;) text += static_cast<char>(c);
    std::fseek(file_, 0, SEEK_END);
    return text;
  }
  // Waits (bounded) for the drawing thread to have written `what`.
  bool WaitFor(const std::string& what) const {
    for (int i = 0; i < 500; ++i) {  // up to 10 s on a loaded machine
      if (Text().find(what) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

 private:
  FILE* file_;
};

TEST(ConsoleProgress, PlainModePrintsWholeLinesWithPercentRateAndEta) {
  ProgressFile out;
  ConsoleProgress p(ProgressOptions{.mode = ProgressOptions::Mode::kPlain,
                                    .label = "build",
                                    .cells_total = 1e6,
                                    .start_after_s = 0,
                                    .out = out.get()});
  p.SetTotal(200);
  p.Add(100);
  ASSERT_TRUE(out.WaitFor("50%")) << out.Text();
  p.Add(100);
  p.Finish(true);
  const std::string text = out.Text();
  EXPECT_EQ(text.find('\r'), std::string::npos) << "plain mode must not redraw in place";
  EXPECT_TRUE(std::regex_search(
      text, std::regex(
                R"(build 50% \(100 of 200 units, .* units/s, ~.* 6D cells/s\), elapsed .*, ETA )")))
      << text;
  EXPECT_NE(text.find("ctab-build: build done in"), std::string::npos) << text;
  EXPECT_NE(text.find("200 units"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

TEST(ConsoleProgress, TerminalModeRedrawsOneLineWithABar) {
  ProgressFile out;
  ConsoleProgress p(ProgressOptions{
      .mode = ProgressOptions::Mode::kTerminal, .start_after_s = 0, .out = out.get()});
  p.SetTotal(4);
  p.Add(1);
  ASSERT_TRUE(out.WaitFor("25.0%")) << out.Text();
  p.Finish(false);
  const std::string text = out.Text();
  EXPECT_EQ(text.front(), '\r');
  EXPECT_NE(text.find("[######..................]"), std::string::npos) << text;
  EXPECT_NE(text.find("ETA"), std::string::npos) << text;
  EXPECT_EQ(text.find("done in"), std::string::npos) << "an unfinished build claims done";
  EXPECT_EQ(text.back(), '\n') << "the bar's line must be ended";
}

TEST(ConsoleProgress, QuietAndShortBuildsPrintNothing) {
  ProgressFile quiet_out, short_out;
  {
    ConsoleProgress quiet(ProgressOptions{.quiet = true,
                                          .mode = ProgressOptions::Mode::kPlain,
                                          .start_after_s = 0,
                                          .out = quiet_out.get()});
    quiet.SetTotal(10);
    quiet.Add(5);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    quiet.Finish(true);
  }
  {
    // A build that ends before start_after_s (1 hour here) shows nothing.
    ConsoleProgress brief(ProgressOptions{
        .mode = ProgressOptions::Mode::kPlain, .start_after_s = 3600, .out = short_out.get()});
    brief.SetTotal(10);
    brief.Add(10);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    brief.Finish(true);
  }
  EXPECT_EQ(quiet_out.Text(), "");
  EXPECT_EQ(short_out.Text(), "");
}

TEST(InterruptHandler, FirstSigintSetsTheFlagSecondKillsAtOnce) {
  EXPECT_EXIT(
      {
        InstallInterruptHandler(true);
        if (InterruptRequested()) _exit(3);
        raise(SIGINT);
        if (!InterruptRequested()) _exit(4);
        raise(SIGINT);  // must not return
        _exit(5);
      },
      ::testing::KilledBySignal(SIGINT), "interrupted again");
}

// ---- The real command ----------------------------------------------------

// two_delta at 32 per axis: 1.07e9 6D cells, a build of minutes, i.e. one
// that is surely still running when the test interrupts it.
constexpr int kLongGrid = 32;
// two_delta at 16 per axis: a build of one to a few seconds on one thread.
constexpr int kMediumGrid = 16;
// Bounds on waiting, generous for a loaded 2-core machine; they only
// decide when a hang counts as a failure.
constexpr double kProgressWaitS = 120;
constexpr double kStopWaitS = 60;

class BuildCommandProgress : public ::testing::Test {
 protected:
  void SetUp() override { std::filesystem::create_directory(dir_.File("tmp")); }

  // Entries of the test directory besides the config and the child's
  // captured output: what a build left behind.
  std::vector<std::string> Leftovers() const {
    std::vector<std::string> left;
    for (const std::string& name : dir_.List()) {
      if (name != "tmp" && name.rfind(".child-", 0) != 0 &&
          name.find(".yaml") == std::string::npos) {
        left.push_back(name);
      }
    }
    for (const auto& e : std::filesystem::directory_iterator(dir_.File("tmp"))) {
      left.push_back("tmp/" + e.path().filename().string());
    }
    return left;
  }

  void InterruptLongBuild(const std::vector<std::string>& extra) {
    const std::string config = dir_.File("long.yaml");
    WriteTwoDeltaConfig(config, kLongGrid);
    std::vector<std::string> argv = {CtabBuildPath(), "build", config, "-o", dir_.File("t.ctab")};
    argv.insert(argv.end(), extra.begin(), extra.end());
    Child child(argv, dir_.path(), {"TMPDIR=" + dir_.File("tmp")});
    // A plain progress line proves the build is under way (and past 1 s).
    ASSERT_TRUE(child.WaitForStderr("ctab-build: build ", kProgressWaitS)) << child.Stderr();
    child.Signal(SIGINT);
    const RunResult r = child.Wait(kStopWaitS);
    EXPECT_FALSE(r.timed_out) << "the build did not stop after SIGINT";
    EXPECT_TRUE(r.exited && r.exit_code == 130) << Describe(r);
    EXPECT_NE(r.err.find("interrupted; stopping"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("cancelled; no table written"), std::string::npos) << r.err;
    EXPECT_EQ(Leftovers(), std::vector<std::string>()) << "no table, temp or shard file may remain";
    // The child led its own process group; workers would have been in it.
    EXPECT_NE(kill(-child.pid(), 0), 0) << "worker processes survived the build";
  }

  TempDir dir_;
};

TEST_F(BuildCommandProgress, CtrlCStopsAnInProcessBuild) { InterruptLongBuild({}); }

TEST_F(BuildCommandProgress, CtrlCStopsAProcessBuildAndItsWorkers) {
  InterruptLongBuild({"--processes", "2", "--threads", "1"});
}

TEST_F(BuildCommandProgress, NonTerminalBuildPrintsPlainProgressLines) {
  const std::string config = dir_.File("long.yaml");
  WriteTwoDeltaConfig(config, kLongGrid);
  Child child({CtabBuildPath(), "build", config, "-o", dir_.File("t.ctab"), "--threads", "1"},
              dir_.path());
  // Two lines: the first after a second, the next one after 5 s or 10 %.
  ASSERT_TRUE(child.WaitForStderr("ctab-build: build ", kProgressWaitS)) << child.Stderr();
  const std::regex line(
      R"(ctab-build: build \d+% \(\S+ of \S+ units, \S+ units/s, ~\S+ 6D cells/s\), elapsed \S+, ETA \S+\n)");
  for (int i = 0; i < 600; ++i) {
    const std::string err = child.Stderr();
    if (std::distance(std::sregex_iterator(err.begin(), err.end(), line), std::sregex_iterator()) >=
        2) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::string err = child.Stderr();
  child.Signal(SIGKILL);
  EXPECT_EQ(err.find('\r'), std::string::npos) << "a pipe got terminal redraws";
  EXPECT_EQ(err.find("\033["), std::string::npos) << "a pipe got escape sequences";
  EXPECT_GE(
      std::distance(std::sregex_iterator(err.begin(), err.end(), line), std::sregex_iterator()), 2)
      << err;
}

TEST_F(BuildCommandProgress, QuietBuildPrintsNothingOnStderr) {
  const std::string config = dir_.File("medium.yaml");
  WriteTwoDeltaConfig(config, kMediumGrid);
  for (const std::vector<std::string>& route :
       {std::vector<std::string>{"--threads", "1"},
        std::vector<std::string>{"--processes", "2", "--threads", "1"}}) {
    std::vector<std::string> args = {"build", config, "-o", dir_.File("q.ctab"), "--quiet"};
    args.insert(args.end(), route.begin(), route.end());
    const RunResult r = RunCtabBuild(args, dir_.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "");
    EXPECT_TRUE(FileExists(dir_.File("q.ctab")));
  }
}

}  // namespace
}  // namespace ctab::testing
