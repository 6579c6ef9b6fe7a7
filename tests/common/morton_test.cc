#include "common/morton.h"

#include <gtest/gtest.h>

#include <ostream>
#include <random>
#include <set>

namespace ctab {
namespace {

struct SpaceCase {
  const char* name;
  int axes;
  std::array<int, kMaxMortonAxes> bits;
};

const SpaceCase kSpaces[] = {
    {"six_equal_4", 6, {4, 4, 4, 4, 4, 4}},
    {"six_equal_10", 6, {10, 10, 10, 10, 10, 10}},
    {"five_mixed", 5, {5, 3, 4, 5, 1, 0}},
    {"four_equal_5", 4, {5, 5, 5, 5, 0, 0}},
    {"six_unequal", 6, {3, 2, 3, 3, 2, 3}},
    {"one_axis", 1, {7, 0, 0, 0, 0, 0}},
};

// Names the case in test listings (instead of a byte dump of the struct).
void PrintTo(const SpaceCase& c, std::ostream* os) { *os << c.name; }

class MortonSpaceTest : public ::testing::TestWithParam<SpaceCase> {};

TEST_P(MortonSpaceTest, EncodeDecodeRoundTripAndBmi2MatchesPortable) {
  const SpaceCase& c = GetParam();
  MortonSpace s(c.axes, c.bits);
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 20000; ++trial) {
    uint32_t idx[kMaxMortonAxes] = {};
    for (int j = 0; j < c.axes; ++j) {
      idx[j] = c.bits[j] == 0 ? 0 : static_cast<uint32_t>(rng() & ((1u << c.bits[j]) - 1));
    }
    uint64_t code = s.EncodePortable(idx);
    ASSERT_LT(code, s.total_bits() == 64 ? ~0ull : (1ull << s.total_bits()));
    ASSERT_EQ(code, s.Encode(idx));
    if (MortonSpace::HasBmi2()) {
      ASSERT_EQ(code, s.EncodeBmi2(idx));
    }
    uint32_t back[kMaxMortonAxes] = {};
    s.DecodePortable(code, back);
    for (int j = 0; j < c.axes; ++j) ASSERT_EQ(back[j], idx[j]);
    uint32_t back2[kMaxMortonAxes] = {};
    s.Decode(code, back2);
    for (int j = 0; j < c.axes; ++j) ASSERT_EQ(back2[j], idx[j]);
  }
}

TEST_P(MortonSpaceTest, MasksPartitionTheCode) {
  const SpaceCase& c = GetParam();
  MortonSpace s(c.axes, c.bits);
  uint64_t all = 0;
  for (int j = 0; j < c.axes; ++j) {
    EXPECT_EQ(all & s.mask(j), 0u) << "axis " << j << " overlaps";
    EXPECT_EQ(__builtin_popcountll(s.mask(j)), c.bits[j]);
    all |= s.mask(j);
  }
  uint64_t expect = s.total_bits() == 64 ? ~0ull : (1ull << s.total_bits()) - 1;
  EXPECT_EQ(all, expect);
}

// A level-l node must be a box of min(2^l, n_j) cells per axis covering the
// contiguous code range [base, base + 2^span_bits(l)).
TEST_P(MortonSpaceTest, NodesAreContiguousBoxes) {
  const SpaceCase& c = GetParam();
  MortonSpace s(c.axes, c.bits);
  if (s.total_bits() > 20) GTEST_SKIP() << "too large to enumerate";
  for (int level = 0; level <= s.max_level(); ++level) {
    uint64_t span = 1ull << s.span_bits(level);
    for (uint64_t base = 0; base < (1ull << s.total_bits()); base += span) {
      uint32_t lo[kMaxMortonAxes], idx[kMaxMortonAxes];
      s.Decode(base, lo);
      for (int j = 0; j < c.axes; ++j) {
        uint32_t size = 1u << std::min(level, c.bits[j]);
        ASSERT_EQ(lo[j] % size, 0u);
      }
      for (uint64_t k = 0; k < span; ++k) {
        s.Decode(base + k, idx);
        for (int j = 0; j < c.axes; ++j) {
          uint32_t size = 1u << std::min(level, c.bits[j]);
          ASSERT_GE(idx[j], lo[j]);
          ASSERT_LT(idx[j], lo[j] + size);
        }
      }
    }
    if (level < s.max_level()) {
      int m = 0;
      for (int j = 0; j < c.axes; ++j) m += c.bits[j] > level ? 1 : 0;
      EXPECT_EQ(s.child_bits(level), m);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Spaces, MortonSpaceTest, ::testing::ValuesIn(kSpaces),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(MortonTest, BitOrderIsAxisZeroMostSignificantWithinALevel) {
  MortonSpace s(2, {2, 2, 0, 0, 0, 0});
  uint32_t a[2] = {1, 0};  // axis 0 low bit
  uint32_t b[2] = {0, 1};  // axis 1 low bit
  uint32_t c[2] = {2, 0};  // axis 0 high bit
  EXPECT_EQ(s.EncodePortable(a), 0b0010u);
  EXPECT_EQ(s.EncodePortable(b), 0b0001u);
  EXPECT_EQ(s.EncodePortable(c), 0b1000u);
}

TEST(MortonTest, AxisWithFewerBitsJoinsOnlyTheLowLevels) {
  MortonSpace s(2, {3, 1, 0, 0, 0, 0});
  uint32_t idx[2] = {0b101, 1};
  // levels 2,1 carry only axis 0; level 0 carries axis 0 then axis 1.
  EXPECT_EQ(s.EncodePortable(idx), 0b1011u);
  EXPECT_EQ(s.span_bits(1), 2);
  EXPECT_EQ(s.span_bits(3), 4);
}

TEST(MortonTest, Log2Exact) {
  EXPECT_EQ(Log2Exact(1), 0);
  EXPECT_EQ(Log2Exact(1024), 10);
  EXPECT_EQ(Log2Exact(0), -1);
  EXPECT_EQ(Log2Exact(12), -1);
}

}  // namespace
}  // namespace ctab
