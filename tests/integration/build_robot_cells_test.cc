// `ctab-build shard --robot-cells FILE` (robot_cells_file.h): the file that
// `build --processes` writes (kept with --keep-shards) gives the shards the
// bytes they have without it, and a truncated, damaged, foreign or
// wrong-grid file is refused with a clear error and no shard file.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

constexpr int kGrid = 8;
constexpr int kShards = 4;

// The robot cells of `config` as `build --processes 2` leaves them in DIR.
std::string KeptRobotCells(const std::string& config, const std::string& keep,
                           const std::string& dir) {
  const RunResult r =
      RunCtabBuild({"build", config, "-o", keep + ".ctab", "--processes", "2", "--threads", "1",
                    "--shards", std::to_string(kShards), "--keep-shards", keep, "--quiet"},
                   dir);
  EXPECT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  const std::string path = keep + "/robot-cells.ctabcells";
  EXPECT_TRUE(FileExists(path));
  return path;
}

class BuildRobotCells : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = dir_.File("cell.yaml");
    WriteTwoDeltaConfig(config_, kGrid);
    cells_ = KeptRobotCells(config_, dir_.File("kept"), dir_.path());
  }

  RunResult Shard(int k, const std::string& cells, const std::string& out) {
    std::vector<std::string> args = {
        "shard", config_, "--shard", Numbered("", k, "/4"), "-o", out, "--threads", "1", "--quiet"};
    if (!cells.empty()) {
      args.push_back("--robot-cells");
      args.push_back(cells);
    }
    return RunCtabBuild(args, dir_.path());
  }

  TempDir dir_;
  std::string config_, cells_;
};

TEST_F(BuildRobotCells, ShardsFromTheFileHaveTheBytesOfShardsFromScratch) {
  for (int k = 0; k < kShards; ++k) {
    SCOPED_TRACE(k);
    const std::string with = dir_.File(Numbered("with", k, ".shard"));
    const std::string without = dir_.File(Numbered("without", k, ".shard"));
    const RunResult a = Shard(k, cells_, with);
    const RunResult b = Shard(k, "", without);
    ASSERT_TRUE(a.exited && a.exit_code == 0) << Describe(a);
    ASSERT_TRUE(b.exited && b.exit_code == 0) << Describe(b);
    EXPECT_TRUE(ReadFileOrDie(with) == ReadFileOrDie(without)) << "shard " << k << " differs";
    // And both are what the process build itself produced.
    EXPECT_TRUE(
        ReadFileOrDie(with) ==
        ReadFileOrDie(dir_.File("kept") + Numbered("/shard-0000", k, "-of-00004.ctabshard")));
  }
}

struct RefusalCase {
  const char* name;
  const char* says;  // in the error message
};

TEST_F(BuildRobotCells, BadFilesAreRefusedClearly) {
  const std::string good = ReadFileOrDie(cells_);
  // Foreign config: same grid, another cell name (config hash).
  const std::string foreign_config = dir_.File("foreign.yaml");
  WriteTwoDeltaConfig(foreign_config, kGrid, "another_cell");
  const std::string foreign =
      KeptRobotCells(foreign_config, dir_.File("kept_foreign"), dir_.path());
  // Wrong grid: the same cell at 4 per axis.
  const std::string coarse_config = dir_.File("coarse.yaml");
  WriteTwoDeltaConfig(coarse_config, 4);
  const std::string coarse = KeptRobotCells(coarse_config, dir_.File("kept_coarse"), dir_.path());

  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x40);
  WriteFileOrDie(dir_.File("truncated.cells"), good.substr(0, good.size() - 100));
  WriteFileOrDie(dir_.File("flipped_byte.cells"), flipped);
  struct Case {
    RefusalCase c;
    std::string path;
  };
  const std::vector<Case> kCases = {
      {{"truncated", "truncated"}, dir_.File("truncated.cells")},
      {{"flipped_byte", "checksum mismatch"}, dir_.File("flipped_byte.cells")},
      {{"foreign_config", "config hash"}, foreign},
      {{"wrong_grid", "computed for grid 4x4x4, this build's grid is 8x8x8"}, coarse},
      {{"missing", "no such robot-cells file"}, dir_.File("no-such.cells")},
      {{"not_a_cells_file", "bad magic"}, dir_.File("kept/shard-00000-of-00004.ctabshard")},
  };
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.c.name);
    const std::string out = dir_.File(std::string(c.c.name) + ".shard");
    const RunResult r = Shard(0, c.path, out);
    EXPECT_TRUE(r.exited && r.exit_code == 1) << Describe(r);
    EXPECT_NE(r.err.find(c.c.says), std::string::npos) << r.err;
    EXPECT_FALSE(FileExists(out)) << "a shard file was written from a bad robot-cells file";
  }
}

}  // namespace
}  // namespace ctab::testing
