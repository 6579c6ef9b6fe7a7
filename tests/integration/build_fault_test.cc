// Worker death during `ctab-build build --processes P`:
// a killed worker's shard is recomputed and the table keeps its bytes; a
// shard whose worker always dies fails the build with a clear error, no
// table and no leftover work directory. Deaths are injected with the shard
// command's test hook CTAB_TEST_KILL_SHARD=K[:N] (SIGKILL on attempts 1..N),
// and exits without output with CTAB_TEST_EXIT0_SHARD=K[:N].
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

constexpr int kGrid = 8;

class BuildFault : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = dir_.File("cell.yaml");
    WriteTwoDeltaConfig(config_, kGrid);
    tmp_ = dir_.File("tmp");
    std::filesystem::create_directory(tmp_);
    const RunResult r = RunCtabBuild(
        {"build", config_, "-o", dir_.File("ref.ctab"), "--threads", "1", "--quiet"}, dir_.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    reference_ = ReadFileOrDie(dir_.File("ref.ctab"));
  }

  RunResult BuildWithKills(const std::string& hook, const std::string& out,
                           const std::string& variable = "CTAB_TEST_KILL_SHARD") {
    // TMPDIR points at a directory of ours so the test can see that the
    // build's work directory is removed.
    return RunCtabBuild({"build", config_, "-o", out, "--processes", "2", "--threads", "1",
                         "--shards", "4", "--quiet"},
                        dir_.path(), {variable + "=" + hook, "TMPDIR=" + tmp_});
  }

  static int Count(const std::string& haystack, const std::string& needle) {
    int n = 0;
    for (size_t at = haystack.find(needle); at != std::string::npos;
         at = haystack.find(needle, at + 1)) {
      ++n;
    }
    return n;
  }

  TempDir dir_;
  std::string config_, tmp_, reference_;
};

struct KillCase {
  const char* name;
  const char* hook;
  int deaths;  // recomputations expected in the messages
};

TEST_F(BuildFault, KilledWorkersAreRecomputedAndTheTableIsIdentical) {
  const KillCase kCases[] = {
      {"first_shard_once", "0", 1},
      {"middle_shard_twice", "2:2", 2},
      {"last_shard_once", "3:1", 1},
  };
  for (const KillCase& c : kCases) {
    SCOPED_TRACE(c.name);
    const std::string out = dir_.File(std::string(c.name) + ".ctab");
    const RunResult r = BuildWithKills(c.hook, out);
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    EXPECT_EQ(Count(r.err, "killed by signal 9"), c.deaths) << r.err;
    EXPECT_EQ(Count(r.err, "recomputing it"), c.deaths) << r.err;
    EXPECT_TRUE(ReadFileOrDie(out) == reference_) << "table differs after recomputed shards";
  }
  EXPECT_TRUE(std::filesystem::is_empty(tmp_)) << "work directory left behind";
}

// The workers of `build --processes` read the robot cells from the file the
// parent wrote (CTAB_TEST_EXPECT_ROBOT_CELLS makes a worker without it
// fail), and a killed worker's recomputation reads it again: the file
// outlives any worker, and the table keeps its bytes.
TEST_F(BuildFault, KilledWorkerIsRecoveredWhenTheRobotCellsFileIsUsed) {
  const std::string keep = dir_.File("kept");
  const std::string out = dir_.File("with_cells.ctab");
  const RunResult r =
      RunCtabBuild({"build", config_, "-o", out, "--processes", "2", "--threads", "1", "--shards",
                    "4", "--keep-shards", keep, "--quiet"},
                   dir_.path(), {"CTAB_TEST_KILL_SHARD=1:2", "CTAB_TEST_EXPECT_ROBOT_CELLS=1"});
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_EQ(Count(r.err, "killed by signal 9"), 2) << r.err;
  EXPECT_EQ(Count(r.err, "no --robot-cells"), 0) << r.err;
  EXPECT_TRUE(ReadFileOrDie(out) == reference_) << "table differs after recomputed shards";
  EXPECT_TRUE(FileExists(keep + "/robot-cells.ctabcells"));
  // The hook itself bites: a shard run without the file fails.
  const RunResult bare = RunCtabBuild({"shard", config_, "--shard", "0/2", "-o",
                                       dir_.File("bare.shard"), "--threads", "1", "--quiet"},
                                      dir_.path(), {"CTAB_TEST_EXPECT_ROBOT_CELLS=1"});
  EXPECT_TRUE(bare.exited && bare.exit_code == 1) << Describe(bare);
  EXPECT_NE(bare.err.find("no --robot-cells"), std::string::npos) << bare.err;
}

TEST_F(BuildFault, AWorkerThatAlwaysDiesFailsTheBuildClearly) {
  const std::string out = dir_.File("never.ctab");
  const RunResult r = BuildWithKills("1:1000", out);
  EXPECT_TRUE(r.exited && r.exit_code == 1) << Describe(r);
  EXPECT_NE(r.err.find("shard 1/4 failed 3 times, giving up"), std::string::npos) << r.err;
  // Each attempt is listed with what happened to it.
  EXPECT_NE(r.err.find("attempt 3: worker pid"), std::string::npos) << r.err;
  EXPECT_FALSE(FileExists(out));
  EXPECT_TRUE(std::filesystem::is_empty(tmp_)) << "work directory left behind";
}

// Workers are persistent (shard --serve): with 2 workers and 4 shards,
// shards 0 and 1 are the first tasks of the two workers and shards 2 and 3
// second ones. A worker killed on its second shard loses only that shard:
// the one it finished before is kept, not recomputed.
TEST_F(BuildFault, AWorkerKilledOnItsSecondShardKeepsItsFirst) {
  for (const char* hook : {"2", "3"}) {
    SCOPED_TRACE(hook);
    const std::string out = dir_.File(std::string("second_") + hook + ".ctab");
    const RunResult r = BuildWithKills(hook, out);
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    EXPECT_EQ(Count(r.err, "killed by signal 9"), 1) << r.err;
    EXPECT_EQ(Count(r.err, "shard " + std::string(hook) + "/4: "), 1) << r.err;
    EXPECT_EQ(Count(r.err, "recomputing it"), 1) << r.err;
    EXPECT_TRUE(ReadFileOrDie(out) == reference_) << "table differs after a recomputed shard";
  }
  EXPECT_TRUE(std::filesystem::is_empty(tmp_)) << "work directory left behind";
}

// A worker that exits 0 while it holds a shard, without writing or
// reporting it, has failed that shard: it is recomputed, or, every time,
// fails the build clearly.
TEST_F(BuildFault, AWorkerExitingZeroWithoutItsShardIsRecomputed) {
  const std::string out = dir_.File("exit0.ctab");
  const RunResult r = BuildWithKills("2", out, "CTAB_TEST_EXIT0_SHARD");
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_EQ(Count(r.err, "exited 0 but wrote no output"), 1) << r.err;
  EXPECT_EQ(Count(r.err, "shard 2/4: "), 1) << r.err;
  EXPECT_TRUE(ReadFileOrDie(out) == reference_) << "table differs after a recomputed shard";

  const std::string never = dir_.File("exit0_never.ctab");
  const RunResult always = BuildWithKills("0:1000", never, "CTAB_TEST_EXIT0_SHARD");
  EXPECT_TRUE(always.exited && always.exit_code == 1) << Describe(always);
  EXPECT_NE(always.err.find("shard 0/4 failed 3 times, giving up"), std::string::npos)
      << always.err;
  EXPECT_FALSE(FileExists(never));
  EXPECT_TRUE(std::filesystem::is_empty(tmp_)) << "work directory left behind";
}

TEST_F(BuildFault, TheHookIsInertForOtherShards) {
  // Shard 9 does not exist in a 4-shard build: nothing dies.
  const std::string out = dir_.File("inert.ctab");
  const RunResult r = BuildWithKills("9:1000", out);
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(ReadFileOrDie(out) == reference_);
}

}  // namespace
}  // namespace ctab::testing
