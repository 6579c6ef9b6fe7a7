// `mpirun -np N ctab-build build --mpi` gives the same bytes as an
// in-process build, with 1, 2 and 3 ranks. Runs on this
// machine only: shared memory and loopback transports, no network.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

constexpr int kGrid = 8;

// Open MPI settings for a test on one machine: only the self and shared
// memory transports (no TCP, so no network beyond this host); the
// single-copy mechanism off because containers often forbid CMA (ptrace);
// and TCP, if some component still wants it, on loopback only.
const std::vector<std::string> kMpiEnv = {
    "OMPI_MCA_btl=self,vader",
    "OMPI_MCA_btl_vader_single_copy_mechanism=none",
    "OMPI_MCA_btl_tcp_if_include=lo",
    "OMPI_MCA_oob_tcp_if_include=lo",
    "OMPI_MCA_rmaps_base_oversubscribe=1",
};

std::vector<std::string> MpiRun(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"mpirun", "--oversubscribe",     "--allow-run-as-root",
                                   "-np",    std::to_string(ranks), CtabBuildPath()};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

class BuildMpi : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveMpirun()) GTEST_SKIP() << "mpirun not found on PATH";
    config_ = dir_.File("cell.yaml");
    WriteTwoDeltaConfig(config_, kGrid);
    const RunResult r = RunCtabBuild(
        {"build", config_, "-o", dir_.File("ref.ctab"), "--threads", "1", "--quiet"}, dir_.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    reference_ = ReadFileOrDie(dir_.File("ref.ctab"));
  }

  TempDir dir_;
  std::string config_, reference_;
};

struct MpiCase {
  const char* name;
  int ranks;
  int shards;  // 0: the default
};

TEST_F(BuildMpi, RanksGiveTheSameBytes) {
  const MpiCase kCases[] = {
      {"one_rank_does_all_shards", 1, 3},
      {"two_ranks", 2, 0},
      {"three_ranks_five_shards", 3, 5},
  };
  for (const MpiCase& c : kCases) {
    SCOPED_TRACE(c.name);
    const std::string out = dir_.File(std::string(c.name) + ".ctab");
    std::vector<std::string> args = {"build", config_,     "-o", out,
                                     "--mpi", "--threads", "1",  "--quiet"};
    if (c.shards > 0) {
      args.push_back("--shards");
      args.push_back(std::to_string(c.shards));
    }
    const RunResult r = RunProcess(MpiRun(c.ranks, args), dir_.path(), kMpiEnv);
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    EXPECT_TRUE(ReadFileOrDie(out) == reference_) << c.name << ": table differs";
  }
}

TEST_F(BuildMpi, ABadConfigFailsOnEveryRankWithoutHanging) {
  const RunResult r = RunProcess(
      MpiRun(2, {"build", dir_.File("missing.yaml"), "-o", dir_.File("x.ctab"), "--mpi"}),
      dir_.path(), kMpiEnv, 120);
  EXPECT_FALSE(r.timed_out);
  EXPECT_TRUE(r.exited && r.exit_code != 0) << Describe(r);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(FileExists(dir_.File("x.ctab")));
}

}  // namespace
}  // namespace ctab::testing
