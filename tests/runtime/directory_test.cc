// The resolved directory (runtime/src/pair_directory.h) answers exactly as
// the plain search and as the brute-force truth: for every layout and fold,
// every directory size from one entry to one entry per key, every 6D cell
// of small synthetic tables; and 10^6 random cells of real tables
// (CTAB_DIRECTORY_TEST_TABLES="a.ctab,b.ctab", e.g. ctab-build outputs of
// configs/two_delta*.yaml; the committed golden tables when unset) at the
// size open chose and at small sizes that force search entries. Through
// CellCollidesByDirectory: a 5D/6D pair's bitmap (bitmap_test.cc) would
// otherwise answer instead of the directory.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "builder/build/table_writer.h"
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
  SyntheticTable s = MakeSyntheticTable(cs.robots, cs.grid, cs.pairs, 42, cs.blobs, cs.noise);
  const std::string bytes = *SerializeTable(s.content);
  std::unique_ptr<rt::Table> t;
  std::string detail;
  ASSERT_EQ(rt::Table::OpenMemory(bytes.data(), bytes.size(), &t, &detail), 0) << detail;
  for (size_t k = 0; k < t->view().pairs.size(); ++k) {
    const rt::PairView& opened = t->view().pairs[k];
    const int total = opened.space.total_bits();
    // The synthetic tables are far below the budget: one entry per key.
    ASSERT_EQ(opened.dir.size(), uint64_t{1} << total);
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
      // As opened, and two small sizes whose blocks mostly hold boundaries.
      const int sizes[] = {-1, total / 2, total / 3};
      for (int bits : sizes) {
        rt::PairView copy;
        const rt::PairView* p = &opened;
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
