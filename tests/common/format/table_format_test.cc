// The word-wise helpers of common/format/table_format.h against bit-by-bit
// references written here: the kind choice decides which slices are stored
// row-coded, so a wrong answer either loses cells or changes the bytes.
#include "common/format/table_format.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace ctab::format {
namespace {

bool BitAt(const std::vector<uint64_t>& w, uint64_t bit) { return ((w[bit / 64] >> (bit % 64)) & 1u) != 0; }

// The definition, one bit at a time: every row is empty or one run.
bool ReferenceRowsAreIntervals(const std::vector<uint64_t>& w, uint32_t rows, uint32_t cols,
                               std::vector<uint32_t>* lo, std::vector<uint32_t>* hi) {
  for (uint32_t r = 0; r < rows; ++r) {
    uint32_t first = 0, last = 0, runs = 0;
    bool prev = false;
    for (uint32_t c = 0; c < cols; ++c) {
      const bool on = BitAt(w, uint64_t{r} * cols + c);
      if (on && !prev) {
        if (++runs > 1) return false;
        first = c;
      }
      if (on) last = c;
      prev = on;
    }
    (*lo)[r] = runs == 0 ? kRowEmptyLo : first;
    (*hi)[r] = runs == 0 ? kRowEmptyHi : last;
  }
  return true;
}

// A rows x cols slice whose rows are, at random, empty, full, one run, one
// cell, or (rarely) two runs or a run with one hole, so both answers and
// runs touching chunk and word boundaries all occur.
std::vector<uint64_t> RandomSlice(std::mt19937_64& rng, uint32_t rows, uint32_t cols) {
  // Exactly the slice's words: a read past them shows under ASan.
  std::vector<uint64_t> w(SliceWords(rows, cols), 0);
  auto set = [&](uint32_t r, uint32_t c) {
    const uint64_t bit = uint64_t{r} * cols + c;
    w[bit / 64] |= uint64_t{1} << (bit % 64);
  };
  std::uniform_int_distribution<uint32_t> col(0, cols - 1);
  for (uint32_t r = 0; r < rows; ++r) {
    const uint32_t kind = static_cast<uint32_t>(rng() % 40);
    uint32_t a = col(rng), b = col(rng);
    if (a > b) std::swap(a, b);
    if (kind < 6) continue;  // empty
    if (kind < 10) {
      a = 0;
      b = cols - 1;  // full
    }
    if (kind < 13) b = a;  // one cell
    for (uint32_t c = a; c <= b; ++c) set(r, c);
    if (kind == 39 && cols >= 3) {  // a second run (or a hole) somewhere
      const uint32_t c = col(rng);
      const uint64_t bit = uint64_t{r} * cols + c;
      w[bit / 64] ^= uint64_t{1} << (bit % 64);
    }
  }
  return w;
}

TEST(BitsAtTest, MatchesBitByBitAtEveryOffsetAndWidth) {
  std::mt19937_64 rng(7);
  std::vector<uint64_t> w(4);
  for (uint64_t& x : w) x = rng();
  for (uint64_t pos = 0; pos + 64 <= 4 * 64; ++pos) {
    for (uint32_t n = 1; n <= 64; ++n) {
      uint64_t want = 0;
      for (uint32_t i = 0; i < n; ++i) want |= uint64_t{BitAt(w, pos + i)} << i;
      ASSERT_EQ(BitsAt(w.data(), pos, n), want) << "pos " << pos << " n " << n;
    }
  }
}

TEST(SliceRowsAreIntervalsTest, MatchesTheBitByBitDefinitionOnRandomSlices) {
  std::mt19937_64 rng(11);
  const uint32_t sizes[] = {1, 2, 3, 5, 7, 8, 31, 32, 33, 63, 64, 65, 96, 127, 128, 130};
  int both = 0, intervals = 0;
  for (uint32_t rows : {1u, 3u, 8u, 32u}) {
    for (uint32_t cols : sizes) {
      for (int trial = 0; trial < 200; ++trial) {
        const std::vector<uint64_t> w = RandomSlice(rng, rows, cols);
        std::vector<uint32_t> lo(rows, 77), hi(rows, 77), want_lo(rows, 77), want_hi(rows, 77);
        const bool want = ReferenceRowsAreIntervals(w, rows, cols, &want_lo, &want_hi);
        const bool got = SliceRowsAreIntervals(w.data(), rows, cols, lo.data(), hi.data());
        ASSERT_EQ(got, want) << rows << " x " << cols << " trial " << trial;
        ASSERT_EQ(SliceRowsAreIntervals(w.data(), rows, cols), want);  // no outputs asked
        if (want) {
          ASSERT_EQ(lo, want_lo) << rows << " x " << cols << " trial " << trial;
          ASSERT_EQ(hi, want_hi) << rows << " x " << cols << " trial " << trial;
        }
        ++both;
        intervals += want;
      }
    }
  }
  // Both answers must have been exercised, or the comparison proves little.
  EXPECT_GT(intervals, both / 10);
  EXPECT_LT(intervals, both - both / 10);
}

}  // namespace
}  // namespace ctab::format
