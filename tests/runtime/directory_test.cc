// The resolved directory (runtime/src/pair_directory.h) answers exactly as
// the plain search and as the brute-force truth: for every layout and fold,
// every directory size from one entry to one entry per key, every 6D cell
// of small synthetic tables; and 10^6 random cells of real tables
// (CTAB_DIRECTORY_TEST_TABLES="a.ctab,b.ctab", e.g. ctab-build outputs of
// configs/two_delta*.yaml; the committed golden tables when unset) at the
// size open chose and at small sizes that force search entries. Through
// CellCollidesByDirectory: a 5D/6D pair's bitmap (bitmap_test.cc) would
// otherwise answer instead of the directory. Open builds a directory only
// for the pairs left without a bitmap (BuildDirectories): the tests here
// build the directories they inspect, and check that open leaves a pair
// with a bitmap without one, one without a bitmap with one, and that every
// query path still answers as the plain search and the truth either way.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "ctab/ctab.h"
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

struct EntryCounts {
  uint64_t hit = 0, empty = 0, search = 0;
};
EntryCounts Count(const rt::PairView& p) {
  EntryCounts c;
  for (uint32_t e : p.dir) {
    if (e & rt::kDirSearch) {
      ++c.search;
    } else if (e & rt::kDirHit) {
      ++c.hit;
    } else {
      ++c.empty;
    }
  }
  return c;
}

class DirectoryTest : public ::testing::TestWithParam<Case> {};

TEST_P(DirectoryTest, EveryDirectorySizeAnswersEveryCellAsSearchAndTruth) {
  const Case& cs = GetParam();
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(cs);
  ASSERT_EQ(o->rc, 0) << o->detail;
  const SyntheticTable& s = o->s;
  const std::unique_ptr<rt::Table>& t = o->t;
  for (size_t k = 0; k < t->view().pairs.size(); ++k) {
    const rt::PairView& opened = t->view().pairs[k];
    const int total = opened.space.total_bits();
    // The synthetic tables are far below the budget: one entry per key
    // (built here: open gives a pair with a bitmap none).
    ASSERT_EQ(rt::DirectoryBitsFor(opened.n, total, t->view().pairs.size()), total);
    for (int bits = 0; bits <= total; ++bits) {
      rt::PairView p = opened;  // spread pointers stay valid: t outlives p
      rt::BuildPairDirectory(&p, bits);
      const EntryCounts n = Count(p);
      if (bits == total) {
        EXPECT_EQ(n.search, 0u) << "one entry per key must resolve every key";
      }
      if (bits == 0) {
        EXPECT_EQ(n.search, 1u);  // the one block holds every node boundary
      }
      EXPECT_EQ(n.hit + n.empty + n.search, uint64_t{1} << bits);
      uint64_t cells = 0, colliding = 0;
      ForEachCell(p, t->view().grid[1], [&](const uint32_t* c) {
        const bool want = s.truths[k].At(c);
        const bool got = rt::CellCollidesByDirectory(p, c);
        ASSERT_EQ(got, want) << "pair " << k << " bits " << bits << " cell " << c[0] << ","
                             << c[1] << "," << c[2] << "," << c[3] << "," << c[4] << "," << c[5];
        ASSERT_EQ(rt::CellCollidesBySearch(p, c), want);
        ++cells;
        colliding += want;
      });
      if (HasFatalFailure()) return;
      ASSERT_GT(colliding, 0u);
      ASSERT_LT(colliding, cells);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, DirectoryTest, ::testing::ValuesIn(SyntheticCases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// Every cell of pair k of view v answers as the plain search and as the
// truth through CellCollides (the bitmap if the pair has one, else the
// directory).
void ExpectCellsAsSearchAndTruth(const rt::TableView& v, size_t k, const PairTruth& truth) {
  const rt::PairView& p = v.pairs[k];
  uint64_t cells = 0, colliding = 0;
  ForEachCell(p, v.grid[1], [&](const uint32_t* c) {
    const bool want = truth.At(c);
    ASSERT_EQ(rt::CellCollides(p, c), want)
        << "pair " << k << " cell " << c[0] << "," << c[1] << "," << c[2] << "," << c[3] << ","
        << c[4] << "," << c[5];
    ASSERT_EQ(rt::CellCollidesBySearch(p, c), want) << "pair " << k;
    ++cells;
    colliding += want;
  });
  if (::testing::Test::HasFatalFailure()) return;
  EXPECT_GT(colliding, 0u) << "pair " << k;
  EXPECT_LT(colliding, cells) << "pair " << k;
}

// Every table-level path (Query: the kernel or the portable path;
// QueryPortable; QueryBatch: the bitmap or directory pipeline) against the
// truth at random points of random cells.
void ExpectQueriesAsTruth(const rt::Table& t, const SyntheticTable& s) {
  const rt::TableView& v = t.view();
  const size_t d = v.axes.size();
  constexpr size_t kQueries = 20000;  // every cell of the small grids many times over
  SplitMix rng(5);
  std::vector<double> q(kQueries * d);
  for (size_t i = 0; i < kQueries; ++i) {
    for (size_t a = 0; a < d; ++a) {
      q[i * d + a] = PointInCell(v.axes[a], rng.Below(v.axes[a].cells), rng.Uniform());
    }
  }
  std::vector<int> results(kQueries);
  std::vector<uint64_t> masks(kQueries);
  ASSERT_EQ(t.QueryBatch(kQueries, q.data(), results.data(), masks.data()), 0);
  size_t bad = 0, colliding = 0;
  for (size_t i = 0; i < kQueries; ++i) {
    const uint64_t want_mask = ReferenceMask(s, &q[i * d]);
    const int want = want_mask != 0 ? CTAB_COLLISION : CTAB_FREE;
    uint64_t mask = 0, portable_mask = 0;
    bad += t.Query(&q[i * d], &mask) != want || mask != want_mask;
    bad += t.QueryPortable(&q[i * d], &portable_mask) != want || portable_mask != want_mask;
    bad += results[i] != want || masks[i] != want_mask;
    colliding += want == CTAB_COLLISION;
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(colliding, 0u);
  EXPECT_LT(colliding, kQueries);
}

class OpenDirectoryTest : public ::testing::TestWithParam<Case> {};

// Open builds no directory for a pair that gets a bitmap (every pair of the
// synthetic tables: far below the budget), and the pair
// still answers every cell as the plain search and the truth, through every
// query path.
TEST_P(OpenDirectoryTest, BitmapPairHasNoDirectoryAndAnswersAsSearch) {
  const Case& cs = GetParam();
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(cs);
  ASSERT_EQ(o->rc, 0) << o->detail;
  const SyntheticTable& s = o->s;
  const std::unique_ptr<rt::Table>& t = o->t;
  const rt::TableView& v = t->view();
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    const rt::PairView& p = v.pairs[k];
    ASSERT_GT(p.n, 0u);
    ASSERT_GT(rt::BitmapBytesFor(p), 0u) << "pair " << k;
    ASSERT_FALSE(p.bitmap.empty()) << "pair " << k;
    EXPECT_TRUE(p.dir.empty()) << "pair " << k << ": a pair with a bitmap needs no directory";
    EXPECT_EQ(p.dir.capacity(), 0u) << "pair " << k << ": no directory memory either";
    ExpectCellsAsSearchAndTruth(v, k, s.truths[k]);
    if (HasFatalFailure()) return;
  }
  ExpectQueriesAsTruth(*t, s);
}

// A pair left without a bitmap (budget 0 here; at open: over the budget or
// memory short) gets its directory from BuildDirectories, at
// the size open chooses, and answers every cell as the plain search and
// the truth; with a budget for the first pair only, that pair keeps its
// bitmap and gets no directory while the others get theirs.
TEST_P(OpenDirectoryTest, PairWithoutBitmapGetsItsDirectory) {
  const Case& cs = GetParam();
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(cs);
  ASSERT_EQ(o->rc, 0) << o->detail;
  const SyntheticTable& s = o->s;
  const std::unique_ptr<rt::Table>& t = o->t;
  const uint64_t first = rt::BitmapBytesFor(t->view().pairs[0]);
  ASSERT_GT(first, 0u);
  for (const uint64_t budget : {uint64_t{0}, first}) {
    SCOPED_TRACE(budget == 0 ? "budget 0" : "budget of the first pair");
    // A copy of the opened view as open leaves it before the bitmaps
    // (spread pointers into t stay valid: t outlives v).
    rt::TableView v = t->view();
    for (rt::PairView& p : v.pairs) {
      // A cleared bitmap at its worst: size 0, but `= {}` keeps the
      // storage (data() not null), and no cells per key (a failed
      // BuildPairBitmap now releases it, ReleaseBitmap).
      p.bitmap = {};
      p.bitmap_cells_per_key = 0;
      ASSERT_TRUE(p.dir.empty());
    }
    const uint64_t used = rt::BuildBitmaps(&v, budget);
    ASSERT_EQ(used, budget);  // the first pair's bitmap fits its own size exactly
    rt::BuildDirectories(&v);
    for (size_t k = 0; k < v.pairs.size(); ++k) {
      const rt::PairView& p = v.pairs[k];
      const bool has_bitmap = budget != 0 && k == 0;
      ASSERT_EQ(!p.bitmap.empty(), has_bitmap) << "pair " << k;
      if (has_bitmap) {
        EXPECT_TRUE(p.dir.empty()) << "pair " << k;
      } else {
        // What the query paths test: a stale data() would send them to an
        // empty bitmap instead of the directory.
        ASSERT_EQ(p.bitmap.data(), nullptr) << "pair " << k;
        const int bits = rt::DirectoryBitsFor(p.n, p.space.total_bits(), v.pairs.size());
        ASSERT_EQ(p.dir.size(), uint64_t{1} << bits) << "pair " << k << ": must get its directory";
        EXPECT_EQ(p.dir_shift, p.space.total_bits() - bits);
      }
      ExpectCellsAsSearchAndTruth(v, k, s.truths[k]);
      if (HasFatalFailure()) return;
    }
    // Idempotent: a second call builds nothing new (and breaks nothing).
    const uint32_t* before = v.pairs.back().dir.data();
    rt::BuildDirectories(&v);
    EXPECT_EQ(v.pairs.back().dir.data(), before);
  }
}

INSTANTIATE_TEST_SUITE_P(Layouts, OpenDirectoryTest, ::testing::ValuesIn(SyntheticCases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// At open itself: a 4D pair whose bitmap (key 16 bits x 32 x 32 slice
// cells = 2^26 bits = 8 MiB) is over open's bitmap budget (here 4 MiB:
// OpenMemoryWithBitmapBudget) gets no bitmap, so open must build its
// directory; it answers as the plain search and the truth through every
// query path (the 4D directory kernel included).
TEST(OpenDirectoryBigTest, FourDPairOverTheBitmapBudgetGetsItsDirectoryAtOpen) {
  const std::array<uint32_t, 3> grid = {16, 16, 32};
  SyntheticTable s =
      MakeSyntheticTable(2, grid, {{0, 1, Layout::k4D, {2, 5}, false, true}}, 42, 6, 200);
  const std::string bytes = *SerializeTable(s.content);
  std::unique_ptr<rt::Table> t;
  std::string detail;
  constexpr uint64_t kBudget = uint64_t{4} << 20;
  ASSERT_EQ(rt::Table::OpenMemoryWithBitmapBudget(bytes.data(), bytes.size(), kBudget, &t, &detail),
            0)
      << detail;
  const rt::PairView& p = t->view().pairs[0];
  ASSERT_EQ(p.dims, 4);
  ASSERT_GT(rt::BitmapBytesFor(p), kBudget) << "must be over the budget";
  ASSERT_TRUE(p.bitmap.empty());
  const int bits = rt::DirectoryBitsFor(p.n, p.space.total_bits(), 1);
  ASSERT_EQ(p.dir.size(), uint64_t{1} << bits) << "a pair without a bitmap must get a directory";
  // Every cell would be 2^26: 10^6 random ones (the directory is one entry
  // per key here, so each draw reads a resolved entry of a random key).
  SplitMix rng(11);
  uint64_t colliding = 0;
  constexpr int kDraws = 1000000;
  for (int i = 0; i < kDraws; ++i) {
    uint32_t c[6];
    for (int j = 0; j < 6; ++j) c[j] = rng.Below(p.axis_cells[j]);
    const bool want = s.truths[0].At(c);
    ASSERT_EQ(rt::CellCollides(p, c), want) << i;
    ASSERT_EQ(rt::CellCollidesBySearch(p, c), want) << i;
    colliding += want;
  }
  EXPECT_GT(colliding, 0u);
  EXPECT_LT(colliding, uint64_t{kDraws});
  ExpectQueriesAsTruth(*t, s);
}

// A table whose only pair has no colliding cell (two robots that never
// meet, pairs listed explicitly) opens, in every layout, folded or not:
// its empty CODES / LEVELS / INTERVALS sections sit at content_end, which
// the reader refused until 2026-12-15 ("CODES lies outside the hashed
// content": the builder's own 6D and 5D output did not open). The pair
// gets no bitmap and the one free directory entry; every query path
// answers free inside the workspaces and outside beyond them.
TEST(OpenDirectoryEmptyTest, TableWithNoCollidingCellOpensAndAnswersFree) {
  for (const Layout layout : {Layout::k6D, Layout::k5D, Layout::k4D}) {
    for (const bool folded : {false, true}) {
      SCOPED_TRACE(std::to_string(static_cast<int>(layout)) + (folded ? " folded" : ""));
      const std::array<uint8_t, 2> split =
          layout == Layout::k5D ? std::array<uint8_t, 2>{5, 0} : std::array<uint8_t, 2>{2, 5};
      SyntheticTable s =
          MakeSyntheticTable(2, {8, 4, 8}, {{0, 1, layout, split, folded, true}}, 42, 0, 0);
      ASSERT_EQ(s.truths[0].count(), 0u);
      const std::string bytes = *SerializeTable(s.content);
      std::unique_ptr<rt::Table> t;
      std::string detail;
      ASSERT_EQ(rt::Table::OpenMemory(bytes.data(), bytes.size(), &t, &detail), 0) << detail;
      const rt::PairView& p = t->view().pairs[0];
      EXPECT_EQ(p.n, 0u);
      EXPECT_TRUE(p.bitmap.empty());
      ASSERT_EQ(p.dir.size(), 1u);
      EXPECT_EQ(p.dir[0], 0u);
      ctab_table* c = nullptr;
      ASSERT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &c), 0);
      const rt::TableView& v = t->view();
      SplitMix rng(3);
      constexpr size_t kQueries = 2000;
      std::vector<double> q(kQueries * 6);
      for (size_t i = 0; i < q.size(); ++i) {
        const AxisGrid& a = v.axes[i % 6];
        q[i] = PointInCell(a, rng.Below(a.cells), rng.Uniform());
      }
      std::vector<int> results(kQueries);
      ASSERT_EQ(t->QueryBatch(kQueries, q.data(), results.data(), nullptr), 0);
      size_t bad = 0;
      for (size_t i = 0; i < kQueries; ++i) {
        const double* x = &q[i * 6];
        uint64_t mask = 1;
        bad += results[i] != CTAB_FREE;
        bad += t->Query(x, &mask) != CTAB_FREE || mask != 0;
        bad += t->QueryPortable(x, nullptr) != CTAB_FREE;
        bad += ctab_query(c, x, nullptr) != CTAB_FREE;
        if (i > 0) bad += ctab_query_motion(c, x - 6, x, nullptr) != CTAB_FREE;
      }
      EXPECT_EQ(bad, 0u);
      double outside[6] = {q[0], q[1], q[2], q[3], q[4], v.axes[5].max + 1};
      EXPECT_EQ(t->Query(outside, nullptr), CTAB_E_OUTSIDE);
      EXPECT_EQ(ctab_query(c, outside, nullptr), CTAB_E_OUTSIDE);
      ctab_close(c);
    }
  }
}

// A pair with no nodes gets no bitmap (BitmapBytesFor 0) and the one free
// entry (DirectoryBitsFor: 0 bits), never read (every path answers free
// before any lookup), also when BuildBitmaps and BuildDirectories run on
// a view whose pair lost its nodes and kept a cleared bitmap's storage.
TEST(OpenDirectoryEmptyTest, PairWithoutNodesGetsOneFreeEntry) {
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(SyntheticCases()[0]);
  ASSERT_EQ(o->rc, 0) << o->detail;
  rt::TableView v = o->t->view();
  rt::PairView& p = v.pairs[0];
  p.n = 0;
  p.bitmap = {};
  ASSERT_EQ(rt::BitmapBytesFor(p), 0u);
  EXPECT_EQ(rt::BuildBitmaps(&v, rt::kBitmapBudgetBytes), 0u);
  rt::BuildDirectories(&v);
  EXPECT_EQ(p.bitmap.data(), nullptr);
  ASSERT_EQ(p.dir.size(), 1u);
  EXPECT_EQ(p.dir[0], 0u);
  ForEachCell(p, v.grid[1], [&](const uint32_t* c) { ASSERT_FALSE(rt::CellCollides(p, c)); });
}

TEST(DirectoryBitsTest, BudgetFloorAndKeySpace) {
  struct Row {
    const char* name;
    uint64_t n;
    int total;
    size_t pairs;
    int want;
  };
  const Row rows[] = {
      {"small_key_space_one_entry_per_key", 1000, 15, 1, 15},
      {"fine_4d_one_entry_per_key", 100000, 19, 1, 19},
      {"6d_budget", 400000, 24, 1, 21},
      {"three_pairs_share_the_budget", 10, 24, 3, 19},
      {"many_nodes_floor", uint64_t{1} << 22, 30, 64, rt::kDirFloorMaxBits},
      {"no_nodes_one_entry", 0, 24, 1, 0},
  };
  for (const Row& r : rows) {
    EXPECT_EQ(rt::DirectoryBitsFor(r.n, r.total, r.pairs), r.want) << r.name;
  }
}

std::vector<std::string> RealTables() { return TablesFromEnvOrGolden("CTAB_DIRECTORY_TEST_TABLES"); }

TEST(RealTableDirectoryTest, MillionRandomCellsAnswerAsThePlainSearch) {
  const std::vector<std::string> tables = RealTables();
  if (tables.empty()) GTEST_SKIP() << "CTAB_DIRECTORY_TEST_TABLES not set";
  for (const std::string& path : tables) {
    std::unique_ptr<rt::Table> t;
    std::string detail;
    ASSERT_EQ(rt::Table::OpenFile(path, &t, &detail), 0) << detail;
    for (size_t k = 0; k < t->view().pairs.size(); ++k) {
      const rt::PairView& opened = t->view().pairs[k];
      const int total = opened.space.total_bits();
      // As opened (or, for a pair open gave a bitmap and no directory, the
      // size open would choose), and two small sizes whose blocks mostly
      // hold boundaries.
      const int sizes[] = {-1, total / 2, total / 3};
      for (int bits : sizes) {
        rt::PairView copy;
        const rt::PairView* p = &opened;
        if (bits < 0 && opened.dir.empty()) {
          bits = rt::DirectoryBitsFor(opened.n, total, t->view().pairs.size());
        }
        if (bits >= 0) {
          copy = opened;
          rt::BuildPairDirectory(&copy, bits);
          p = &copy;
        }
        SplitMix rng(99);
        std::array<uint32_t, 6> n = p->axis_cells;
        if (p->folded) n[1] = n[4] = t->view().grid[1];
        uint64_t colliding = 0;
        constexpr int kDraws = 1000000;  // the brief's 1e6 cells per table
        for (int i = 0; i < kDraws; ++i) {
          uint32_t c[6];
          for (int j = 0; j < 6; ++j) c[j] = rng.Below(n[j]);
          const bool got = rt::CellCollidesByDirectory(*p, c);
          ASSERT_EQ(got, rt::CellCollidesBySearch(*p, c)) << path << " pair " << k << " bits " << bits;
          colliding += got;
        }
        EXPECT_GT(colliding, 0u) << path;
        const EntryCounts e = Count(*p);
        std::printf("%s pair %zu: dir 2^%d entries (%.1f %% search), %d/%d colliding\n",
                    path.c_str(), k, total - p->dir_shift, 100.0 * e.search / p->dir.size(),
                    static_cast<int>(colliding), kDraws);
      }
    }
  }
}

}  // namespace
}  // namespace ctab::testing
