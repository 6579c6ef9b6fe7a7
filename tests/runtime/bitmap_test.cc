// The resolved bitmap (runtime/src/pair_bitmap.h) answers exactly as the
// plain search, the directory and the brute-force truth: every 6D cell of
// every synthetic table (all layouts, folded, multi-pair); 10^6 random
// cells of real tables (CTAB_BITMAP_TEST_TABLES="a.ctab,b.ctab", e.g.
// ctab-build outputs of configs/two_delta*.yaml; the committed golden
// tables when unset). A negative control flips one bit of a built bitmap
// and requires the same comparison to fail; the budget test checks that a
// pair over budget keeps the directory and still answers right.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <memory>
#include <string>
#include <vector>

#include "builder/build/table_writer.h"
#include "runtime/src/pair_bitmap.h"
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

struct Opened {
  SyntheticTable s;
  std::string bytes;
  std::unique_ptr<rt::Table> t;
};
std::unique_ptr<Opened> Open(const Case& cs) {
  auto o = std::make_unique<Opened>();
  o->s = MakeSyntheticTable(cs.robots, cs.grid, cs.pairs, 42, cs.blobs, cs.noise);
  o->bytes = *SerializeTable(o->s.content);
  std::string detail;
  EXPECT_EQ(rt::Table::OpenMemory(o->bytes.data(), o->bytes.size(), &o->t, &detail), 0) << detail;
  return o;
}

class BitmapTest : public ::testing::TestWithParam<Case> {};

TEST_P(BitmapTest, EveryCellAnswersAsSearchDirectoryAndTruth) {
  const std::unique_ptr<Opened> o = Open(GetParam());
  ASSERT_NE(o->t, nullptr);
  const rt::TableView& v = o->t->view();
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    const rt::PairView& p = v.pairs[k];
    // Synthetic tables are far below the budget and the 4D cap: every pair
    // has one.
    ASSERT_EQ(p.bitmap.size() * 8, rt::BitmapBytesFor(p)) << "pair " << k;
    ASSERT_GT(p.bitmap.size(), 0u);
    uint64_t cells = 0, colliding = 0;
    ForEachCell(p, v.grid[1], [&](const uint32_t* c) {
      const bool want = o->s.truths[k].At(c);
      ASSERT_EQ(rt::CellCollides(p, c), want)
          << "pair " << k << " cell " << c[0] << "," << c[1] << "," << c[2] << "," << c[3] << ","
          << c[4] << "," << c[5];
      ASSERT_EQ(rt::CellCollidesBySearch(p, c), want);
      ASSERT_EQ(rt::CellCollidesByDirectory(p, c), want);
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
  const std::unique_ptr<Opened> o = Open(GetParam());
  ASSERT_NE(o->t, nullptr);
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

// A budget that holds only the first pair's bitmap: the others keep the
// directory (no bitmap) and every pair still answers every cell right.
TEST(BitmapBudgetTest, PairsOverBudgetKeepTheDirectory) {
  const std::vector<Case> cases = SyntheticCases();
  const auto it = std::find_if(cases.begin(), cases.end(),
                               [](const Case& c) { return c.name == "three_robots_mixed"; });
  ASSERT_NE(it, cases.end());
  const std::unique_ptr<Opened> o = Open(*it);
  ASSERT_NE(o->t, nullptr);
  rt::TableView v = o->t->view();  // a copy to rebuild (spread pointers into o->t stay valid)
  ASSERT_EQ(v.pairs[0].dims, 6);
  ASSERT_EQ(v.pairs[1].dims, 5);
  const uint64_t first = rt::BitmapBytesFor(v.pairs[0]);
  ASSERT_GT(first, 0u);
  ASSERT_GT(rt::BitmapBytesFor(v.pairs[1]), 0u);
  for (rt::PairView& p : v.pairs) p.bitmap = {};
  EXPECT_EQ(rt::BuildBitmaps(&v, first), first);
  EXPECT_FALSE(v.pairs[0].bitmap.empty());
  EXPECT_TRUE(v.pairs[1].bitmap.empty()) << "over budget: must keep the directory";
  EXPECT_TRUE(v.pairs[2].bitmap.empty()) << "over budget: must keep the directory";
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    ForEachCell(v.pairs[k], v.grid[1], [&](const uint32_t* c) {
      ASSERT_EQ(rt::CellCollides(v.pairs[k], c), o->s.truths[k].At(c)) << "pair " << k;
    });
  }
  // Budget 0: none.
  for (rt::PairView& p : v.pairs) p.bitmap = {};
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
  const std::unique_ptr<Opened> o = Open(SyntheticCases()[0]);
  ASSERT_NE(o->t, nullptr);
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
      std::printf("%s pair %zu (%dD): bitmap %.1f MiB, %d/%d colliding\n", path.c_str(), k, p.dims,
                  p.bitmap.size() * 8.0 / (1 << 20), static_cast<int>(colliding), kDraws);
    }
  }
  EXPECT_GT(with_bitmap, 0);
}

}  // namespace
}  // namespace ctab::testing
