// Golden files (tests/runtime/golden/vN_*.ctab): the writer must still
// produce exactly the current version's (v2_*) bytes from the same content,
// and the reader must still open every version's files and give the
// recorded answers (vN_*.answers: one query per line, 3 numbers per robot,
// then the expected ctab_query result and pair mask). Version 1 files are
// no longer written (writers write version 2) but are still read: each v1
// file answers every cell exactly as the v2 file of the same content.
//
// The golden content comes from MakeSyntheticTable with the fixed arguments
// below; that generator is therefore frozen: if it must change, add new
// golden files (v2_* or new names) instead of editing these. Old golden
// files are never edited.
//
// The version 3 (three-valued) golden files need a real exact model, so
// they are built and checked with the builder's tests
// (tests/builder/shard/three_valued_golden_test.cc).
//
// To create the files once (refuses to overwrite):
//   CTAB_WRITE_GOLDEN=1 build/tests/runtime/ctab_runtime_golden_test
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "common/format/table_writer.h"
#include "common/format/table_format.h"
#include "ctab/ctab.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

struct Golden {
  std::string name;
  int robots;
  std::array<uint32_t, 3> grid;
  std::vector<PairSpec> pairs;
  uint64_t seed;
  uint32_t version;  // format version the file was written in
};

std::vector<Golden> Goldens() {
  const std::vector<PairSpec> multi = {{0, 1, Layout::k6D, {2, 5}, true, true},
                                       {0, 2, Layout::k5D, {0, 0}, false, true},
                                       {1, 2, Layout::k4D, {1, 4}, true, true}};
  return {
      {"v1_6d", 2, {4, 4, 4}, {{0, 1, Layout::k6D, {2, 5}, false, true}}, 101, 1},
      {"v1_5d_folded", 2, {4, 4, 4}, {{0, 1, Layout::k5D, {5, 0}, true, true}}, 102, 1},
      {"v1_4d", 2, {4, 4, 4}, {{0, 1, Layout::k4D, {2, 5}, false, true}}, 103, 1},
      {"v1_multi", 3, {4, 2, 4}, multi, 104, 1},
      // Version 2: the same contents, plus a 4D table with both slice kinds.
      {"v2_6d", 2, {4, 4, 4}, {{0, 1, Layout::k6D, {2, 5}, false, true}}, 101, 2},
      {"v2_5d_folded", 2, {4, 4, 4}, {{0, 1, Layout::k5D, {5, 0}, true, true}}, 102, 2},
      {"v2_4d", 2, {4, 4, 4}, {{0, 1, Layout::k4D, {2, 5}, false, true}}, 103, 2},
      {"v2_multi", 3, {4, 2, 4}, multi, 104, 2},
      {"v2_4d_mixed_kinds",
       2,
       {8, 4, 8},
       {{0, 1, Layout::k4D, {2, 5}, true, true, SliceMark::kCombHalf}},
       105,
       2},
  };
}

std::string Dir() { return std::string(CTAB_SOURCE_DIR) + "/tests/runtime/golden/"; }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void PrintTo(const Golden& g, std::ostream* os) { *os << g.name; }

class GoldenTest : public ::testing::TestWithParam<Golden> {
 protected:
  SyntheticTable Make() const {
    const Golden& g = GetParam();
    return MakeSyntheticTable(g.robots, g.grid, g.pairs, g.seed, 3, 4);
  }
};

TEST_P(GoldenTest, WriterStillProducesTheGoldenBytes) {
  const Golden& g = GetParam();
  if (g.version != format::kTwoValuedVersion) {
    GTEST_SKIP() << g.name << ": version " << g.version << " is read, no longer written";
  }
  SyntheticTable t = Make();
  Result<std::string> bytes = SerializeTable(t.content);
  ASSERT_TRUE(bytes.ok());
  const std::string path = Dir() + g.name + ".ctab";
  if (std::getenv("CTAB_WRITE_GOLDEN") != nullptr) {
    ASSERT_FALSE(std::ifstream(path).good()) << path << " exists; golden files are never rewritten";
    ASSERT_TRUE(WriteFileAtomically(path, *bytes).ok());
    // Recorded answers: random points, every robot inside.
    SplitMix rng(g.seed);
    std::ofstream out(Dir() + g.name + ".answers");
    out.precision(17);
    for (int i = 0; i < 500; ++i) {
      std::vector<double> tcp;
      for (int r = 0; r < g.robots; ++r) {
        for (int a = 0; a < 3; ++a) {
          const AxisGrid ax = GridOf(t.content, r, a);
          tcp.push_back(PointInCell(ax, rng.Below(ax.cells), rng.Uniform()));
          out << tcp.back() << ' ';
        }
      }
      const uint64_t mask = ReferenceMask(t, tcp.data());
      out << (mask ? 1 : 0) << ' ' << mask << '\n';
    }
  }
  const std::string golden = ReadFile(path);
  ASSERT_FALSE(golden.empty()) << "missing " << path;
  EXPECT_EQ(golden.size(), bytes->size());
  EXPECT_TRUE(golden == *bytes) << g.name << ": the writer's bytes changed; a format change "
                                   "needs a new version and new golden files";
}

TEST_P(GoldenTest, ReaderStillAnswersFromTheGoldenFile) {
  const Golden& g = GetParam();
  ctab_table* t = nullptr;
  ASSERT_EQ(ctab_open((Dir() + g.name + ".ctab").c_str(), &t), 0) << ctab_last_error_detail();
  ASSERT_EQ(ctab_robot_count(t), g.robots);
  std::ifstream in(Dir() + g.name + ".answers");
  ASSERT_TRUE(in.good());
  int lines = 0, colliding = 0;
  std::vector<double> tcp(3 * g.robots);
  int want;
  uint64_t want_mask;
  while (true) {
    for (double& v : tcp) in >> v;
    in >> want >> want_mask;
    if (!in) break;
    uint64_t mask;
    EXPECT_EQ(ctab_query(t, tcp.data(), &mask), want) << "line " << lines + 1;
    EXPECT_EQ(mask, want_mask) << "line " << lines + 1;
    ++lines;
    colliding += want;
  }
  EXPECT_EQ(lines, 500);
  EXPECT_GT(colliding, 0);
  EXPECT_LT(colliding, lines);
  ctab_close(t);
}

TEST_P(GoldenTest, OpensAsItsVersionAndOlderVersionsAnswerEveryCellAsTheCurrent) {
  const Golden& g = GetParam();
  std::unique_ptr<rt::Table> t;
  std::string detail;
  ASSERT_EQ(rt::Table::OpenFile(Dir() + g.name + ".ctab", &t, &detail), 0) << detail;
  EXPECT_EQ(t->view().format_version, g.version);
  for (const rt::PairView& p : t->view().pairs) {
    if (p.dims != 4) continue;
    if (g.version == 1) {
      EXPECT_EQ(p.row_slice_count, 0u);  // every v1 slice is a bitmap
    }
    if (g.name.find("mixed_kinds") != std::string::npos) {
      EXPECT_GT(p.row_slice_count, 0u);
      EXPECT_LT(p.row_slice_count, p.slice_count);
    }
  }
  if (g.version == format::kTwoValuedVersion) return;
  // The current-version file of the same content (same name after "vN_").
  std::string current = "v";
  current += std::to_string(format::kTwoValuedVersion);
  current.append(g.name, g.name.find('_'), std::string::npos);
  std::unique_ptr<rt::Table> now;
  ASSERT_EQ(rt::Table::OpenFile(Dir() + current + ".ctab", &now, &detail), 0) << detail;
  ASSERT_EQ(now->view().pairs.size(), t->view().pairs.size());
  uint64_t cells = 0, colliding = 0;
  for (size_t k = 0; k < t->view().pairs.size(); ++k) {
    const rt::PairView& old_p = t->view().pairs[k];
    const rt::PairView& new_p = now->view().pairs[k];
    std::array<uint32_t, 6> n = old_p.axis_cells;
    if (old_p.folded) n[1] = n[4] = t->view().grid[1];
    uint32_t c[6] = {};
    while (true) {
      const bool want = rt::CellCollides(new_p, c);
      ASSERT_EQ(rt::CellCollides(old_p, c), want) << g.name << " pair " << k;
      ASSERT_EQ(rt::CellCollidesBySearch(old_p, c), want) << g.name << " pair " << k;
      ++cells;
      colliding += want;
      int j = 0;
      for (; j < 6; ++j) {
        if (++c[j] < n[j]) break;
        c[j] = 0;
      }
      if (j == 6) break;
    }
  }
  EXPECT_GT(colliding, 0u);
  EXPECT_LT(colliding, cells);
}

INSTANTIATE_TEST_SUITE_P(Versions, GoldenTest, ::testing::ValuesIn(Goldens()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace ctab::testing
