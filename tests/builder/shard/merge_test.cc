// ShardConcatenator and CheckSameBuild (builder/shard/merge.h): shards
// appended one at a time give the table MergeShards gives for the same set,
// and the checks refuse shards that overlap or belong to another build.
#include "builder/shard/merge.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "common/format/table_writer.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {

using testing::LoadConfig;

using MergeCase = testing::SmallBuildCase;
constexpr const auto& kCases = testing::kSmallBuildCases;

BuildOptions OptionsOf(const MergeCase& c) {
  BuildOptions options;
  options.threads = 1;
  options.table.layout = c.layout;
  options.table.threshold = c.threshold;
  return options;
}

std::vector<std::string> ShardBytes(const MergeCase& c, uint32_t count) {
  const CellConfig config = LoadConfig(c.config, {4, 4, 4});
  std::vector<std::string> out;
  for (uint32_t k = 0; k < count; ++k) {
    Result<std::string> bytes = ComputeShard(config, OptionsOf(c), {k, count});
    EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
    out.push_back(bytes.ok() ? *bytes : std::string());
  }
  return out;
}

std::vector<ShardFile> Parsed(const std::vector<std::string>& bytes) {
  std::vector<ShardFile> out;
  for (const std::string& b : bytes) {
    Result<ShardFile> f = ParseShard(b, "shard");
    EXPECT_TRUE(f.ok()) << f.status().ToString();
    if (f.ok()) out.push_back(std::move(f).value());
  }
  return out;
}

std::string TableBytes(Result<TableContent> content) {
  EXPECT_TRUE(content.ok()) << content.status().ToString();
  if (!content.ok()) return "";
  Result<std::string> bytes = SerializeTable(*content);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  return bytes.ok() ? *bytes : "";
}

class ShardConcatenatorTest : public ::testing::TestWithParam<MergeCase> {};

TEST_P(ShardConcatenatorTest, AppendingInOrderGivesTheTableOfMergeShards) {
  const MergeCase& c = GetParam();
  constexpr uint32_t kShards = 5;
  const std::vector<std::string> bytes = ShardBytes(c, kShards);
  std::vector<std::string> names;
  for (uint32_t k = 0; k < kShards; ++k) names.push_back("shard " + std::to_string(k));
  const std::string merged = TableBytes(MergeShards(bytes, names));
  ASSERT_FALSE(merged.empty());
  // Whole build in one shard: the same bytes (so the merge is not vacuous).
  const CellConfig config = LoadConfig(c.config, {4, 4, 4});
  EXPECT_TRUE(TableBytes(BuildTable(config, OptionsOf(c))) == merged);

  // The concatenator, seeded from a later shard's header (any shard may
  // arrive first), appended in index order.
  std::vector<ShardFile> shards = Parsed(bytes);
  ASSERT_EQ(shards.size(), kShards);
  ShardConcatenator concatenator(shards[3]);
  for (ShardFile& s : shards) ASSERT_TRUE(concatenator.Append(&s).ok());
  EXPECT_TRUE(TableBytes(std::move(concatenator).Finish()) == merged);
}

TEST_P(ShardConcatenatorTest, AShardAppendedTwiceOverlapsTheOneBefore) {
  const MergeCase& c = GetParam();
  std::vector<ShardFile> shards = Parsed(ShardBytes(c, 3));
  ASSERT_EQ(shards.size(), 3u);
  // A shard with nodes in some pair, appended after itself.
  int k = -1;
  for (int i = 0; i < 3 && k < 0; ++i) {
    for (const ShardPair& p : shards[i].pairs) {
      if (p.nodes.size() > 0) k = i;
    }
  }
  ASSERT_GE(k, 0) << "no shard has nodes: the case tests nothing";
  ShardFile copy = shards[k];
  ShardConcatenator concatenator(shards[0]);
  for (int i = 0; i <= k; ++i) ASSERT_TRUE(concatenator.Append(&shards[i]).ok());
  const Status s = concatenator.Append(&copy);
  EXPECT_EQ(s.code(), StatusCode::kCorrupt) << s.ToString();
  EXPECT_NE(s.message().find("overlaps the shard before it"), std::string::npos) << s.ToString();
}

INSTANTIATE_TEST_SUITE_P(Cases, ShardConcatenatorTest, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(CheckSameBuild, RefusesShardsOfAnotherBuild) {
  const MergeCase base = kCases[0];
  MergeCase other_layout = base;
  other_layout.layout = Layout::k6D;
  const ShardFile ref = Parsed(ShardBytes(base, 2))[0];
  const ShardFile same = Parsed(ShardBytes(base, 2))[1];
  const ShardFile layout = Parsed(ShardBytes(other_layout, 2))[1];
  const ShardFile count = Parsed(ShardBytes(base, 3))[1];
  const ShardFile config = Parsed(ShardBytes(kCases[4], 2))[1];
  EXPECT_TRUE(CheckSameBuild(same, "b", ref, "a").ok());
  struct Refusal {
    const char* name;
    const ShardFile* file;
    const char* expected;
  };
  const Refusal kRefusals[] = {
      {"other_options", &layout, "built with other options"},
      {"other_shard_count", &count, "part of a 3-shard build"},
      {"other_config", &config, "built from another config"},
  };
  for (const Refusal& r : kRefusals) {
    SCOPED_TRACE(r.name);
    const Status s = CheckSameBuild(*r.file, "b", ref, "a");
    EXPECT_EQ(s.code(), StatusCode::kMismatch) << s.ToString();
    EXPECT_NE(s.message().find(r.expected), std::string::npos) << s.ToString();
  }
}

}  // namespace
}  // namespace ctab
