// `ctab-build merge` refuses an incomplete or inconsistent set of shard
// files with a clear error naming the problem and the file, and writes no
// table.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

constexpr int kGrid = 4;  // 4096 robot-cell pairs: each shard is instant
constexpr int kShards = 4;

// Shards of the main build and of a few foreign builds, made once.
class MergeRefusal : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    WriteTwoDeltaConfig(dir_->File("cell.yaml"), kGrid);
    WriteTwoDeltaConfig(dir_->File("other.yaml"), 2 * kGrid);  // another config hash
    for (int k = 0; k < kShards; ++k) {
      MakeShard("cell.yaml", k, kShards, {}, Shard(k));
    }
    MakeShard("other.yaml", 2, kShards, {}, "other_config.shard");
    MakeShard("cell.yaml", 2, kShards, {"--layout", "6d"}, "other_layout.shard");
    MakeShard("cell.yaml", 2, kShards + 1, {}, "other_count.shard");
    const std::string good = ReadFileOrDie(dir_->File(Shard(2)));
    std::string flipped = good;
    flipped[flipped.size() / 2] ^= 0x10;
    WriteFileOrDie(dir_->File("flipped.shard"), flipped);
    WriteFileOrDie(dir_->File("truncated.shard"), good.substr(0, good.size() / 2));
    WriteFileOrDie(dir_->File("not_a_shard.shard"), "cell: two_delta\n");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static std::string Shard(int k) { return Numbered("s", k, ".shard"); }

  static void MakeShard(const std::string& config, int k, int count,
                        const std::vector<std::string>& flags, const std::string& out) {
    std::vector<std::string> args = {
        "shard",     config, "--shard", std::to_string(k) + "/" + std::to_string(count), "-o", out,
        "--threads", "1",    "--quiet"};
    args.insert(args.end(), flags.begin(), flags.end());
    const RunResult r = RunCtabBuild(args, dir_->path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  }

  static TempDir* dir_;
};

TempDir* MergeRefusal::dir_ = nullptr;

struct RefusalCase {
  const char* name;
  // Shard files passed to merge (names in the suite's directory).
  std::vector<std::string> files;
  // Every one of these must appear in the error.
  std::vector<std::string> expected;
};

const RefusalCase kCases[] = {
    {"missing_shard", {"s0.shard", "s1.shard", "s3.shard"}, {"missing 1 of 4 shards", "2/4"}},
    {"duplicate_shard",
     {"s0.shard", "s1.shard", "s2.shard", "s2.shard", "s3.shard"},
     {"duplicate shard 2/4"}},
    {"duplicate_shard_in_another_file",
     {"s0.shard", "s1.shard", "s2.shard", "s1.shard"},
     {"duplicate shard 1/4", "s1.shard"}},
    {"foreign_config",
     {"s0.shard", "s1.shard", "other_config.shard", "s3.shard"},
     {"other_config.shard", "foreign shard", "another config"}},
    {"foreign_options",
     {"s0.shard", "s1.shard", "other_layout.shard", "s3.shard"},
     {"other_layout.shard", "foreign shard", "other options"}},
    {"foreign_shard_count",
     {"s0.shard", "s1.shard", "other_count.shard", "s3.shard"},
     {"other_count.shard", "foreign shard", "5-shard build"}},
    {"corrupt_flipped_byte",
     {"s0.shard", "s1.shard", "flipped.shard", "s3.shard"},
     {"flipped.shard", "not a valid shard file", "checksum mismatch"}},
    {"corrupt_truncated",
     {"s0.shard", "s1.shard", "truncated.shard", "s3.shard"},
     {"truncated.shard", "not a valid shard file"}},
    {"not_a_shard_file",
     {"s0.shard", "s1.shard", "not_a_shard.shard", "s3.shard"},
     {"not_a_shard.shard", "bad magic"}},
    {"file_does_not_exist",
     {"s0.shard", "s1.shard", "nowhere.shard", "s3.shard"},
     {"nowhere.shard", "cannot open"}},
};

TEST_F(MergeRefusal, CompleteSetMerges) {
  // The control: the same files, complete and consistent, do merge.
  std::vector<std::string> args = {"merge"};
  for (int k = kShards - 1; k >= 0; --k) args.push_back(Shard(k));
  args.push_back("-o");
  args.push_back("good.ctab");
  const RunResult r = RunCtabBuild(args, dir_->path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_TRUE(FileExists(dir_->File("good.ctab")));
}

TEST_F(MergeRefusal, EachBadSetIsRefusedWithItsReason) {
  for (const RefusalCase& c : kCases) {
    SCOPED_TRACE(c.name);
    const std::string out = std::string(c.name) + ".ctab";
    std::vector<std::string> args = {"merge"};
    args.insert(args.end(), c.files.begin(), c.files.end());
    args.push_back("-o");
    args.push_back(out);
    const RunResult r = RunCtabBuild(args, dir_->path());
    EXPECT_TRUE(r.exited && r.exit_code == 1) << Describe(r);
    for (const std::string& text : c.expected) {
      EXPECT_NE(r.err.find(text), std::string::npos) << "missing '" << text << "' in:\n" << r.err;
    }
    EXPECT_FALSE(FileExists(dir_->File(out))) << "a refused merge wrote a table";
  }
}

// Layout flags on merge cannot change what the shards sampled: matching
// flags are accepted, others refused.
TEST_F(MergeRefusal, LayoutFlagsMustMatchTheShards) {
  struct FlagCase {
    const char* name;
    std::vector<std::string> flags;
    const char* expected;  // nullptr: must merge
  };
  const FlagCase kFlagCases[] = {
      {"matching_layout", {"--layout", "4d", "--split", "z,z'"}, nullptr},
      {"other_layout", {"--layout", "6d"}, "--layout does not match the shards"},
      {"other_split", {"--split", "y,y'"}, "--split does not match the shards"},
      {"other_threshold", {"--threshold", "5"}, "--threshold does not match the shards"},
  };
  for (const FlagCase& c : kFlagCases) {
    SCOPED_TRACE(c.name);
    const std::string out = std::string(c.name) + ".ctab";
    std::vector<std::string> args = {"merge", Shard(0), Shard(1), Shard(2), Shard(3), "-o", out};
    args.insert(args.end(), c.flags.begin(), c.flags.end());
    const RunResult r = RunCtabBuild(args, dir_->path());
    if (c.expected == nullptr) {
      EXPECT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
      EXPECT_TRUE(FileExists(dir_->File(out)));
    } else {
      EXPECT_TRUE(r.exited && r.exit_code == 1) << Describe(r);
      EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
      EXPECT_FALSE(FileExists(dir_->File(out)));
    }
  }
}

}  // namespace
}  // namespace ctab::testing
