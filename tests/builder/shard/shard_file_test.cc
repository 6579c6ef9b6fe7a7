// shard_file.h: a shard file survives SerializeShard(ParseShard(bytes))
// byte for byte, every truncation and every flipped byte is refused, and a
// damaged file whose checksum was made to match again (what a fuzzer would
// find first) never crashes the parser: it is either refused or parsed into
// a shard that serializes back to exactly the damaged bytes, so nothing the
// parser accepts is silently changed on the way to the merge.
#include "builder/shard/shard_file.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "common/xxhash64.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {

using testing::LoadConfig;

using ShardCase = testing::SmallBuildCase;
constexpr const auto& kCases = testing::kSmallBuildCases;

std::string ShardBytes(const ShardCase& c, uint32_t index, uint32_t count) {
  const CellConfig config = LoadConfig(c.config, {4, 4, 4});
  BuildOptions options;
  options.threads = 1;
  options.table.layout = c.layout;
  options.table.threshold = c.threshold;
  Result<std::string> bytes = ComputeShard(config, options, {index, count});
  EXPECT_TRUE(bytes.ok()) << c.name << ": " << bytes.status().ToString();
  return bytes.ok() ? *bytes : std::string();
}

// Replaces the trailing XXH64 so that the checksum matches the body again.
void FixChecksum(std::string* bytes) {
  const size_t body = bytes->size() - 8;
  const uint64_t h = Xxh64(bytes->data(), body);
  for (int i = 0; i < 8; ++i) (*bytes)[body + i] = static_cast<char>((h >> (8 * i)) & 0xff);
}

class ShardFileTest : public ::testing::TestWithParam<ShardCase> {};

TEST_P(ShardFileTest, RoundTripIsByteIdentical) {
  for (uint32_t k = 0; k < 2; ++k) {
    const std::string bytes = ShardBytes(GetParam(), k, 2);
    ASSERT_FALSE(bytes.empty());
    Result<ShardFile> parsed = ParseShard(bytes, "shard");
    ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
    EXPECT_EQ(parsed->shard_index, k);
    EXPECT_EQ(parsed->shard_count, 2u);
    EXPECT_TRUE(SerializeShard(*parsed) == bytes) << "shard " << k;
  }
}

TEST_P(ShardFileTest, EveryTruncationIsRefused) {
  const std::string bytes = ShardBytes(GetParam(), 0, 2);
  ASSERT_FALSE(bytes.empty());
  for (size_t n = 0; n < bytes.size(); ++n) {
    Result<ShardFile> parsed = ParseShard(bytes.substr(0, n), "shard");
    EXPECT_FALSE(parsed.ok()) << "a prefix of " << n << " of " << bytes.size()
                              << " bytes was accepted";
  }
}

TEST_P(ShardFileTest, EveryFlippedByteIsRefused) {
  const std::string bytes = ShardBytes(GetParam(), 1, 2);
  ASSERT_FALSE(bytes.empty());
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string damaged = bytes;
    damaged[i] = static_cast<char>(damaged[i] ^ 0x10);
    EXPECT_FALSE(ParseShard(damaged, "shard").ok()) << "byte " << i << " flipped was accepted";
  }
}

TEST_P(ShardFileTest, DamageBehindAValidChecksumIsRefusedOrKeptExactly) {
  const std::string bytes = ShardBytes(GetParam(), 0, 2);
  ASSERT_FALSE(bytes.empty());
  const uint8_t kMasks[] = {0x01, 0x80, 0xff};
  uint64_t refused = 0, accepted = 0;
  for (size_t i = 0; i + 8 < bytes.size(); ++i) {
    for (uint8_t m : kMasks) {
      std::string damaged = bytes;
      damaged[i] = static_cast<char>(damaged[i] ^ m);
      FixChecksum(&damaged);
      Result<ShardFile> parsed = ParseShard(damaged, "shard");
      if (!parsed.ok()) {
        ++refused;
        continue;
      }
      ++accepted;
      EXPECT_TRUE(SerializeShard(*parsed) == damaged)
          << "byte " << i << " ^ " << int{m} << ": accepted but not kept exactly";
    }
  }
  // Most damage is structural (sizes, counts, versions, node order, ids):
  // a parser that checked nothing but the checksum would accept it all.
  EXPECT_GT(refused, accepted) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(Cases, ShardFileTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<ShardCase>& i) {
                           return std::string(i.param.name);
                         });

}  // namespace
}  // namespace ctab
