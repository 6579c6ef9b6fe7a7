// Tables are byte-identical whatever processes, threads, shards or order
// built them: every route through `ctab-build build` and
// `shard` + `merge` must reproduce the in-process reference byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

// two_delta at 8 cells per axis: 2.6e5 6D cells, a fraction of a second
// per build, with colliding and free regions (two_delta's workspaces overlap).
constexpr int kGrid = 8;

class BuildIdentical : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = dir_.File("cell.yaml");
    WriteTwoDeltaConfig(config_, kGrid);
    const RunResult r = RunCtabBuild(
        {"build", config_, "-o", dir_.File("ref.ctab"), "--threads", "1", "--quiet"}, dir_.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    reference_ = ReadFileOrDie(dir_.File("ref.ctab"));
    ASSERT_GT(reference_.size(), 64u);
  }

  TempDir dir_;
  std::string config_;
  std::string reference_;
};

struct Route {
  const char* name;
  int processes;
  int threads;
  int shards;  // 0: not given
};

// Process, thread and shard counts that cover every route, plus in-process
// sharding (P = 1, S > 1).
const Route kRoutes[] = {
    {"P1_T1_S1", 1, 1, 1},
    {"P1_T2_S1", 1, 2, 1},
    {"P2_T1_S4", 2, 1, 4},
    {"P2_T2_S7", 2, 2, 7},
    {"P3_T1_S5", 3, 1, 5},
    {"P1_T2_S3", 1, 2, 3},
    {"P2_T1_default_shards", 2, 1, 0},
};

TEST_F(BuildIdentical, EveryProcessThreadShardRouteGivesTheSameBytes) {
  for (const Route& route : kRoutes) {
    SCOPED_TRACE(route.name);
    const std::string out = dir_.File(std::string(route.name) + ".ctab");
    std::vector<std::string> args = {"build",       config_,
                                     "-o",          out,
                                     "--processes", std::to_string(route.processes),
                                     "--threads",   std::to_string(route.threads),
                                     "--quiet"};
    if (route.shards > 0) {
      args.push_back("--shards");
      args.push_back(std::to_string(route.shards));
    }
    const RunResult r = RunCtabBuild(args, dir_.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    EXPECT_TRUE(ReadFileOrDie(out) == reference_) << route.name << " differs from the reference";
  }
}

TEST_F(BuildIdentical, ShardFilesMergedInAnyOrderGiveTheSameBytes) {
  constexpr int kShards = 5;
  std::vector<std::string> files;
  for (int k = 0; k < kShards; ++k) {
    files.push_back(dir_.File(Numbered("s", k, ".shard")));
    const RunResult r = RunCtabBuild(
        {"shard", config_, "--shard", std::to_string(k) + "/" + std::to_string(kShards), "-o",
         files.back(), "--threads", "1", "--quiet"},
        dir_.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  }
  // Reversed, then a few seeded shuffles: the order on the command line
  // (and so the order the merge reads them) must not matter.
  std::vector<std::vector<std::string>> orders = {files};
  std::reverse(orders.back().begin(), orders.back().end());
  std::mt19937 rng(20261214);
  for (int i = 0; i < 3; ++i) {
    orders.push_back(files);
    std::shuffle(orders.back().begin(), orders.back().end(), rng);
  }
  for (size_t i = 0; i < orders.size(); ++i) {
    SCOPED_TRACE("order " + std::to_string(i));
    const std::string out = dir_.File(Numbered("merged", static_cast<long>(i), ".ctab"));
    std::vector<std::string> args = {"merge", "--config", config_};
    args.insert(args.end(), orders[i].begin(), orders[i].end());
    args.push_back("-o");
    args.push_back(out);
    const RunResult r = RunCtabBuild(args, dir_.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    EXPECT_TRUE(ReadFileOrDie(out) == reference_) << "merged table differs from the reference";
  }
}

TEST_F(BuildIdentical, KeptShardsOfAProcessBuildMergeToTheSameBytes) {
  const std::string keep = dir_.File("kept");
  const RunResult r =
      RunCtabBuild({"build", config_, "-o", dir_.File("p.ctab"), "--processes", "2", "--threads",
                    "1", "--shards", "3", "--keep-shards", keep, "--quiet"},
                   dir_.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  std::vector<std::string> args = {"merge", "--config", config_};
  int shard_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(keep)) {
    if (e.path().extension() == ".ctabshard") {
      args.push_back(e.path().string());
      ++shard_files;
    }
  }
  ASSERT_EQ(shard_files, 3);
  args.push_back("-o");
  args.push_back(dir_.File("m.ctab"));
  const RunResult m = RunCtabBuild(args, dir_.path());
  ASSERT_TRUE(m.exited && m.exit_code == 0) << Describe(m);
  EXPECT_TRUE(ReadFileOrDie(dir_.File("p.ctab")) == reference_);
  EXPECT_TRUE(ReadFileOrDie(dir_.File("m.ctab")) == reference_);
}

// The build time is the only field allowed to differ between builds; it
// comes from SOURCE_DATE_EPOCH when set, so a different epoch must change
// the bytes (else the comparisons above would prove less than they claim).
TEST_F(BuildIdentical, BuildTimeComesFromSourceDateEpoch) {
  const std::string out = dir_.File("later.ctab");
  const RunResult r = RunCtabBuild({"build", config_, "-o", out, "--threads", "1", "--quiet"},
                                   dir_.path(), {"SOURCE_DATE_EPOCH=1700000000"});
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  const std::string later = ReadFileOrDie(out);
  EXPECT_EQ(later.size(), reference_.size());
  EXPECT_FALSE(later == reference_);
}

TEST_F(BuildIdentical, MergeWithoutTheConfigIsTwoValuedAndAnotherConfigIsRefused) {
  const std::string shard = dir_.File("all.shard");
  RunResult r = RunCtabBuild({"shard", config_, "--shard", "0/1", "-o", shard, "--quiet"},
                             dir_.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  // No config: the two-valued table, as `build --cells two` writes it.
  r = RunCtabBuild({"build", config_, "-o", dir_.File("two.ctab"), "--cells", "two", "--quiet"},
                   dir_.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  r = RunCtabBuild({"merge", shard, "-o", dir_.File("m2.ctab")}, dir_.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_TRUE(ReadFileOrDie(dir_.File("m2.ctab")) == ReadFileOrDie(dir_.File("two.ctab")));
  EXPECT_FALSE(ReadFileOrDie(dir_.File("m2.ctab")) == reference_);
  // Another config's model is refused, and no table written.
  const std::string other = dir_.File("other.yaml");
  WriteTwoDeltaConfig(other, kGrid * 2);
  r = RunCtabBuild({"merge", "--config", other, shard, "-o", dir_.File("bad.ctab")}, dir_.path());
  EXPECT_TRUE(r.exited && r.exit_code == 1) << Describe(r);
  EXPECT_NE(r.err.find("not the config the shards were built from"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_.File("bad.ctab")));
  // --cells three without the model cannot be made.
  r = RunCtabBuild({"merge", shard, "-o", dir_.File("x.ctab"), "--cells", "three"}, dir_.path());
  EXPECT_TRUE(r.exited && r.exit_code == 2) << Describe(r);
}

}  // namespace
}  // namespace ctab::testing
