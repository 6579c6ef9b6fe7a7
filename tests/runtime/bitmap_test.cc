// The resolved bitmap (runtime/src/pair_bitmap.h) answers exactly as the
// plain search, the directory and the brute-force truth: every 6D cell of
// every synthetic table (all layouts, folded, multi-pair); 10^6 random
// cells of real tables (CTAB_BITMAP_TEST_TABLES="a.ctab,b.ctab", e.g.
// ctab-build outputs of configs/two_delta*.yaml; the committed golden
// tables when unset). A negative control flips one bit of a built bitmap
// and requires the same comparison to fail; the budget test checks that a
// pair over budget keeps the directory and still answers right. The block
// summary (BuildBitmapSummary) is checked against its bitmap bit by bit on
// the same tables and on a multi-word-block case.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <memory>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_directory.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"
#include "tests/runtime/golden_tables.h"
#include "tests/runtime/pair_cells.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

using Case = SyntheticCase;

// Cells of p where the bitmap answer (CellCollides with a bitmap) differs
// from the plain search.
uint64_t Mismatches(const rt::PairView& p, uint32_t grid_y) {
  uint64_t bad = 0;
  ForEachCell(p, grid_y, [&](const uint32_t* c) {
    bad += rt::CellCollides(p, c) != rt::CellCollidesBySearch(p, c);
  });
  return bad;
}

class BitmapTest : public ::testing::TestWithParam<Case> {};

TEST_P(BitmapTest, EveryCellAnswersAsSearchDirectoryAndTruth) {
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(GetParam());
  ASSERT_EQ(o->rc, 0) << o->detail;
  const rt::TableView& v = o->t->view();
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    const rt::PairView& p = v.pairs[k];
    // Synthetic tables are far below the budget: every pair
    // has one.
    ASSERT_EQ(p.bitmap.size() * 8, rt::BitmapBytesFor(p)) << "pair " << k;
    ASSERT_GT(p.bitmap.size(), 0u);
    // The directory, built here (open need not build it for a pair with a
    // bitmap): the third answer compared.
    rt::PairView with_dir = p;
    rt::BuildPairDirectory(&with_dir,
                           rt::DirectoryBitsFor(p.n, p.space.total_bits(), v.pairs.size()));
    uint64_t cells = 0, colliding = 0;
    ForEachCell(p, v.grid[1], [&](const uint32_t* c) {
      const bool want = o->s.truths[k].At(c);
      ASSERT_EQ(rt::CellCollides(p, c), want)
          << "pair " << k << " cell " << c[0] << "," << c[1] << "," << c[2] << "," << c[3] << ","
          << c[4] << "," << c[5];
      ASSERT_EQ(rt::CellCollidesBySearch(p, c), want);
      ASSERT_EQ(rt::CellCollidesByDirectory(with_dir, c), want);
      ++cells;
      colliding += want;
    });
    if (HasFatalFailure()) return;
    ASSERT_GT(colliding, 0u);
    ASSERT_LT(colliding, cells);
  }
}

// The comparison above can fail: one flipped bit at a colliding cell and
// one at a free cell are each found.
TEST_P(BitmapTest, NegativeControlFlippedBitIsCaught) {
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(GetParam());
  ASSERT_EQ(o->rc, 0) << o->detail;
  const rt::TableView& v = o->t->view();
  int checked = 0;
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    const rt::PairView& opened = v.pairs[k];
    if (opened.bitmap.empty()) continue;
    ASSERT_EQ(Mismatches(opened, v.grid[1]), 0u);
    for (const bool colliding : {true, false}) {
      // The first cell (in ForEachCell order) whose truth is `colliding`.
      uint32_t cell[6] = {};
      bool found = false;
      ForEachCell(opened, v.grid[1], [&](const uint32_t* c) {
        if (!found && o->s.truths[k].At(c) == colliding) {
          std::copy(c, c + 6, cell);
          found = true;
        }
      });
      ASSERT_TRUE(found);
      rt::PairView p = opened;  // copies the bitmap; spread pointers stay valid
      uint32_t f[6];
      std::copy(cell, cell + 6, f);
      rt::FoldCell(p, f);
      const uint64_t i = rt::BitmapIndex(p, rt::KeyCode(p, f), f);
      p.bitmap[i >> 6] ^= uint64_t{1} << (i & 63);
      EXPECT_GE(Mismatches(p, v.grid[1]), 1u) << "pair " << k << " colliding " << colliding;
      EXPECT_NE(rt::CellCollides(p, cell), colliding);
      ++checked;
    }
  }
  if (checked == 0) GTEST_SKIP() << "no 5D/6D pair";
}

INSTANTIATE_TEST_SUITE_P(Layouts, BitmapTest, ::testing::ValuesIn(SyntheticCases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// The state BuildBitmapSummary must give block k of 2^shift bits of w,
// bit by bit (the short last block has only the bits w holds).
uint32_t BlockStateBitByBit(const std::vector<uint64_t, rt::HugePageAllocator<uint64_t>>& w,
                            int shift, uint64_t k) {
  const uint64_t bits = w.size() * 64;
  const uint64_t b = k << shift, e = std::min(bits, (k + 1) << shift);
  uint64_t set = 0;
  for (uint64_t i = b; i < e; ++i) set += rt::BitmapBit(w.data(), i);
  return set == 0 ? rt::kSummaryFree : set == e - b ? rt::kSummaryCollides : rt::kSummaryMixed;
}

// Checks p's summary against its bitmap: every block's state, the block
// size (the smallest power of two of words that fits kSummaryMaxBytes)
// and the count of blocks; returns the states seen.
std::array<uint64_t, 3> ExpectSummaryOfBitmap(const rt::PairView& p) {
  std::array<uint64_t, 3> seen{};
  const uint64_t words = p.bitmap.size();
  EXPECT_GE(p.summary_shift, 6);
  const uint64_t block_words = uint64_t{1} << (p.summary_shift - 6);
  const uint64_t blocks = (words + block_words - 1) / block_words;
  const uint64_t max_blocks = rt::kSummaryMaxBytes * 4;  // 2 bits each
  EXPECT_LE(blocks, max_blocks);
  if (p.summary_shift > 6) {
    EXPECT_GT((words + block_words / 2 - 1) / (block_words / 2), max_blocks);
  }
  EXPECT_EQ(p.summary.size(), (blocks + 31) / 32);
  for (uint64_t k = 0; k < blocks; ++k) {
    const uint32_t want = BlockStateBitByBit(p.bitmap, p.summary_shift, k);
    const uint32_t got = rt::SummaryState(p.summary.data(), k);
    EXPECT_EQ(got, want) << "block " << k;
    if (got != want) break;
    ++seen[want];
  }
  return seen;
}

TEST_P(BitmapTest, SummaryStatesAreTheBitmapsBlocks) {
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(GetParam());
  ASSERT_EQ(o->rc, 0) << o->detail;
  for (const rt::PairView& p : o->t->view().pairs) {
    ASSERT_FALSE(p.bitmap.empty());
    ASSERT_FALSE(p.summary.empty()) << "built with the bitmap at open";
    const std::array<uint64_t, 3> seen = ExpectSummaryOfBitmap(p);
    EXPECT_GT(seen[rt::kSummaryMixed], 0u) << "a weak case: no mixed block";
  }
}

// Blocks of more than one word (a bitmap over 2^17 words) and a short last
// block: a bitmap of 3 * 2^17 + 5 words, free, colliding and mixed runs.
TEST(BitmapSummaryTest, MultiWordBlocksAndAShortLastBlock) {
  rt::PairView p;
  const uint64_t words = 3 * (uint64_t{1} << 17) + 5;
  p.bitmap.assign(words, 0);
  SplitMix rng(5);
  for (uint64_t i = 0; i < words; i += 8) {
    const uint64_t kind = rng.Below(3);  // 8 words free, colliding or random
    for (uint64_t j = i; j < std::min(words, i + 8); ++j) {
      p.bitmap[j] = kind == 0 ? 0 : kind == 1 ? ~uint64_t{0} : rng.Next();
    }
  }
  p.bitmap.back() = ~uint64_t{0};  // the short last block: colliding
  ASSERT_TRUE(rt::BuildBitmapSummary(&p));
  EXPECT_EQ(p.summary_shift, 6 + 2);  // 4 words a block: 2^17 blocks at most
  const std::array<uint64_t, 3> seen = ExpectSummaryOfBitmap(p);
  for (uint64_t n : seen) EXPECT_GT(n, 0u);
  EXPECT_EQ(rt::SummaryState(p.summary.data(), (words - 1) >> 2), rt::kSummaryCollides);
  // No bitmap: no summary.
  rt::PairView none;
  EXPECT_FALSE(rt::BuildBitmapSummary(&none));
  EXPECT_TRUE(none.summary.empty());
}

// A budget that holds only the first pair's bitmap: the others keep the
// directory (no bitmap) and every pair still answers every cell right.
TEST(BitmapBudgetTest, PairsOverBudgetKeepTheDirectory) {
  const std::vector<Case> cases = SyntheticCases();
  const auto it = std::find_if(cases.begin(), cases.end(),
                               [](const Case& c) { return c.name == "three_robots_mixed"; });
  ASSERT_NE(it, cases.end());
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(*it);
  ASSERT_EQ(o->rc, 0) << o->detail;
  rt::TableView v = o->t->view();  // a copy to rebuild (spread pointers into o->t stay valid)
  ASSERT_EQ(v.pairs[0].dims, 6);
  ASSERT_EQ(v.pairs[1].dims, 5);
  const uint64_t first = rt::BitmapBytesFor(v.pairs[0]);
  ASSERT_GT(first, 0u);
  ASSERT_GT(rt::BitmapBytesFor(v.pairs[1]), 0u);
  for (rt::PairView& p : v.pairs) rt::ReleaseBitmap(&p);
  EXPECT_EQ(rt::BuildBitmaps(&v, first), first);
  rt::BuildDirectories(&v);  // as open does: the pairs left without a bitmap get one
  EXPECT_FALSE(v.pairs[0].bitmap.empty());
  EXPECT_FALSE(v.pairs[0].summary.empty());
  for (size_t k : {1, 2}) {
    // Over budget: no bitmap, no memory behind one, and a directory that
    // the answers below really come from.
    EXPECT_TRUE(v.pairs[k].bitmap.empty()) << "over budget: pair " << k;
    EXPECT_EQ(v.pairs[k].bitmap.data(), nullptr) << "pair " << k;
    EXPECT_TRUE(v.pairs[k].summary.empty()) << "pair " << k;
    EXPECT_FALSE(v.pairs[k].dir.empty()) << "pair " << k;
  }
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    ForEachCell(v.pairs[k], v.grid[1], [&](const uint32_t* c) {
      ASSERT_EQ(rt::CellCollides(v.pairs[k], c), o->s.truths[k].At(c)) << "pair " << k;
    });
  }
  // Budget 0: none.
  for (rt::PairView& p : v.pairs) rt::ReleaseBitmap(&p);
  EXPECT_EQ(rt::BuildBitmaps(&v, 0), 0u);
  for (const rt::PairView& p : v.pairs) EXPECT_TRUE(p.bitmap.empty());
}

// The bitmap's memory (huge_pages.h): 2 MiB aligned (so the kernel can
// back it with huge pages), zero-filled, writable, freed without error; a
// 1 MiB bitmap still gets a whole huge-page block.
TEST(HugePagesTest, AlignedZeroedBlocks) {
  for (const size_t bytes : {rt::kHugePageMin, rt::kHugePageMin + 4096, size_t{5} << 20}) {
    auto* p = static_cast<uint8_t*>(rt::AllocHuge(bytes));
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % rt::kHugePageSize, 0u) << bytes;
    EXPECT_EQ(p[0], 0);
    EXPECT_EQ(p[bytes - 1], 0);
    p[0] = p[bytes - 1] = 1;
    rt::FreeHuge(p, bytes);
  }
  // Not a page multiple: the over-mapped tail past the last page must be
  // unmapped at once (else each block leaks up to 2 MiB): msync of the
  // page after the block's last page finds nothing mapped (ENOMEM).
  const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  for (const size_t bytes : {rt::kHugePageMin + 100, rt::kHugePageMin + page}) {
    auto* p = static_cast<uint8_t*>(rt::AllocHuge(bytes));
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % rt::kHugePageSize, 0u);
    uint8_t* after = p + (bytes + page - 1) / page * page;
    errno = 0;
    EXPECT_EQ(::msync(after, page, MS_ASYNC), -1) << bytes;
    EXPECT_EQ(errno, ENOMEM) << bytes;
    EXPECT_EQ(::msync(after - page, page, MS_ASYNC), 0) << "the last page is mapped";
    rt::FreeHuge(p, bytes);
  }
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(SyntheticCases()[0]);
  ASSERT_EQ(o->rc, 0) << o->detail;
  const rt::PairView& p = o->t->view().pairs[0];
  ASSERT_FALSE(p.bitmap.empty());
  EXPECT_GE(p.bitmap.capacity() * 8, rt::kHugePageMin);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(p.bitmap.data()) % rt::kHugePageSize, 0u);
}

std::vector<std::string> RealTables() { return TablesFromEnvOrGolden("CTAB_BITMAP_TEST_TABLES"); }

TEST(RealTableBitmapTest, MillionRandomCellsAnswerAsThePlainSearch) {
  int with_bitmap = 0;
  for (const std::string& path : RealTables()) {
    std::unique_ptr<rt::Table> t;
    std::string detail;
    ASSERT_EQ(rt::Table::OpenFile(path, &t, &detail), 0) << detail;
    for (size_t k = 0; k < t->view().pairs.size(); ++k) {
      const rt::PairView& p = t->view().pairs[k];
      if (p.dims != 4 && p.n > 0) {
        // Every 5D/6D pair of the golden and shipped tables is under budget.
        ASSERT_FALSE(p.bitmap.empty()) << path << " pair " << k;
      }
      if (p.bitmap.empty()) continue;
      ++with_bitmap;
      SplitMix rng(7);
      std::array<uint32_t, 6> n = p.axis_cells;
      if (p.folded) n[1] = n[4] = t->view().grid[1];
      uint64_t colliding = 0;
      constexpr int kDraws = 1000000;  // 1e6 cells per pair
      for (int i = 0; i < kDraws; ++i) {
        uint32_t c[6];
        for (int j = 0; j < 6; ++j) c[j] = rng.Below(n[j]);
        const bool got = rt::CellCollides(p, c);
        ASSERT_EQ(got, rt::CellCollidesBySearch(p, c)) << path << " pair " << k;
        colliding += got;
      }
      EXPECT_GT(colliding, 0u) << path;
      // Its block summary, block by block, bit by bit.
      ASSERT_FALSE(p.summary.empty()) << path;
      const std::array<uint64_t, 3> seen = ExpectSummaryOfBitmap(p);
      const double blocks = static_cast<double>(seen[0] + seen[1] + seen[2]);
      std::printf(
          "%s pair %zu (%dD): bitmap %.1f MiB, %d/%d colliding; summary %.1f KiB, "
          "blocks of %d bits free %.3f colliding %.3f mixed %.3f\n",
          path.c_str(), k, p.dims, p.bitmap.size() * 8.0 / (1 << 20), static_cast<int>(colliding),
          kDraws, p.summary.size() * 8.0 / 1024, 1 << p.summary_shift, seen[0] / blocks,
          seen[1] / blocks, seen[2] / blocks);
    }
  }
  EXPECT_GT(with_bitmap, 0);
}

}  // namespace
}  // namespace ctab::testing
