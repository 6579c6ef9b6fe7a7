// The version 2 slice store (schemas/table_format.md "the row-coded slice
// store"): the canonical kind predicate on named slices, the kinds each
// named synthetic case must produce, every cell of every stored slice of
// either kind read back through the runtime's SliceHolds equal to the
// content's bitmap, the writer's canonical numbering (row-coded first, each
// kind in content order) and its refusal of dirty padding bits.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "common/format/table_format.h"
#include "runtime/src/pair_directory.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

namespace fmt = format;

// A rows x cols bitmap from strings of '#' (set) and '.' (clear), row 0 first.
std::vector<uint64_t> Bitmap(const std::vector<std::string>& rows) {
  const uint32_t cols = static_cast<uint32_t>(rows[0].size());
  std::vector<uint64_t> w(fmt::SliceWords(static_cast<uint32_t>(rows.size()), cols), 0);
  for (size_t r = 0; r < rows.size(); ++r) {
    for (uint32_t c = 0; c < cols; ++c) {
      const uint64_t bit = r * cols + c;
      if (rows[r][c] == '#') w[bit / 64] |= uint64_t{1} << (bit % 64);
    }
  }
  return w;
}

TEST(SliceRowsAreIntervalsTest, NamedSlices) {
  struct Case {
    const char* name;
    std::vector<std::string> rows;
    bool intervals;
    std::vector<uint32_t> lo, hi;  // when intervals
  };
  const Case cases[] = {
      {"all_empty", {"....", "...."}, true, {1, 1}, {0, 0}},
      {"full_rows", {"####", "####"}, true, {0, 0}, {3, 3}},
      {"one_cell_first_and_last_column", {"#...", "...#"}, true, {0, 3}, {0, 3}},
      {"runs_and_an_empty_row", {".##.", "....", "###."}, true, {1, 1, 0}, {2, 0, 2}},
      {"two_runs_in_last_row", {".##.", "#.##"}, false, {}, {}},
      {"two_runs_in_first_row", {"#.#.", "####"}, false, {}, {}},
      {"one_column", {"#", ".", "#"}, true, {0, 1, 0}, {0, 0, 0}},
      {"eight_columns_across_a_word",
       {"..######", "#######.", "........", "#......#", "########", "........", "........",
        "...##..."},
       false,
       {},
       {}},
  };
  for (const Case& c : cases) {
    const uint32_t rows = static_cast<uint32_t>(c.rows.size());
    const uint32_t cols = static_cast<uint32_t>(c.rows[0].size());
    const std::vector<uint64_t> w = Bitmap(c.rows);
    std::vector<uint32_t> lo(rows, 99), hi(rows, 99);
    EXPECT_EQ(fmt::SliceRowsAreIntervals(w.data(), rows, cols, lo.data(), hi.data()), c.intervals)
        << c.name;
    if (c.intervals) {
      EXPECT_EQ(lo, c.lo) << c.name;
      EXPECT_EQ(hi, c.hi) << c.name;
    }
  }
}

TEST(RowFieldTest, WidthsAndSizes) {
  // w = log2(cols), at least 1; the field is 2w bits; one guard word.
  EXPECT_EQ(fmt::RowEndBits(1), 1);
  EXPECT_EQ(fmt::RowEndBits(2), 1);
  EXPECT_EQ(fmt::RowEndBits(32), 5);
  EXPECT_EQ(fmt::RowEndBits(1024), 10);
  EXPECT_EQ(fmt::RowFieldBits(32), 10);
  EXPECT_EQ(fmt::RowSliceWords(0, 32, 32), 1u);
  EXPECT_EQ(fmt::RowSliceWords(1, 32, 32), 5u + 1);  // 320 bits: 40 bytes a 32 x 32 slice
  EXPECT_EQ(fmt::RowSliceWords(3, 8, 8), 3u + 1);    // 3 * 8 * 6 = 144 bits
  EXPECT_EQ(fmt::RowField(1, 0, 32), 1u);            // the empty code
  EXPECT_EQ(fmt::RowField(3, 17, 32), 3u | (17u << 5));
}

std::unique_ptr<rt::Table> Open(const std::string& bytes) {
  std::unique_ptr<rt::Table> t;
  std::string detail;
  EXPECT_EQ(rt::Table::OpenMemory(bytes.data(), bytes.size(), &t, &detail), 0) << detail;
  return t;
}

class SliceStoreTest : public ::testing::TestWithParam<SyntheticCase> {};

// Every node's stored slice, read cell by cell through SliceHolds (the
// query's payload test), equals the content's bitmap; the numbering is
// canonical; the case has the kinds its name promises.
TEST_P(SliceStoreTest, StoredSlicesEqualTheContentAndKindsAreCanonical) {
  const SyntheticCase& c = GetParam();
  const SyntheticTable s = MakeSyntheticTable(c.robots, c.grid, c.pairs, 42, c.blobs, c.noise);
  const std::string bytes = *SerializeTable(s.content);
  std::unique_ptr<rt::Table> t = Open(bytes);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->view().format_version, fmt::kTwoValuedVersion);
  int pairs_4d = 0;
  for (size_t k = 0; k < s.content.pairs.size(); ++k) {
    const PairTable& cp = s.content.pairs[k];
    const rt::PairView& p = t->view().pairs[k];
    if (cp.layout != Layout::k4D) continue;
    ++pairs_4d;
    const uint32_t rows = cp.slice_rows, cols = cp.slice_cols;
    const uint64_t w = fmt::SliceWords(rows, cols);
    uint64_t want_rows = 0;
    for (uint32_t id = 0; id < cp.slice_count(); ++id) {
      want_rows += fmt::SliceRowsAreIntervals(&cp.slice_words[id * w], rows, cols);
    }
    ASSERT_EQ(p.slice_count, cp.slice_count());
    ASSERT_EQ(p.row_slice_count, want_rows);
    // Content id -> file id: kind by the predicate, order kept per kind.
    std::vector<int64_t> file_of(cp.slice_count(), -1);
    for (uint32_t n = 0; n < p.n; ++n) {
      const uint64_t file_id = rt::SliceIdOf(p, n);
      const uint32_t content_id = cp.slice_of_node[n];
      if (file_of[content_id] < 0) file_of[content_id] = static_cast<int64_t>(file_id);
      ASSERT_EQ(file_of[content_id], static_cast<int64_t>(file_id)) << "node " << n;
      const uint64_t* bm = &cp.slice_words[content_id * w];
      EXPECT_EQ(file_id < p.row_slice_count, fmt::SliceRowsAreIntervals(bm, rows, cols))
          << "node " << n;
      uint32_t cell[6] = {};
      for (uint32_t r = 0; r < rows; ++r) {
        for (uint32_t q = 0; q < cols; ++q) {
          cell[p.split0] = r;
          cell[p.split1] = q;
          const uint64_t bit = uint64_t{r} * cols + q;
          const bool want = (bm[bit / 64] >> (bit % 64)) & 1u;
          ASSERT_EQ(rt::SliceHolds(p, file_id, cell), want)
              << c.name << " node " << n << " cell " << r << "," << q;
        }
      }
    }
    int64_t last_row = -1, last_bitmap = -1;
    for (uint32_t id = 0; id < cp.slice_count(); ++id) {
      if (file_of[id] < 0) continue;  // no node uses it (the synthetic encoder interns all)
      const bool row_coded = file_of[id] < static_cast<int64_t>(p.row_slice_count);
      int64_t& last = row_coded ? last_row : last_bitmap;
      EXPECT_GT(file_of[id], last) << "content order not kept within a kind";
      last = file_of[id];
    }
    const std::string name = c.name;
    if (name.find("all_row_coded") != std::string::npos) {
      EXPECT_EQ(p.row_slice_count, p.slice_count) << name;
    } else if (name.find("all_bitmaps") != std::string::npos) {
      EXPECT_EQ(p.row_slice_count, 0u) << name;
    } else if (name.find("mixed_kinds") != std::string::npos) {
      EXPECT_GT(p.row_slice_count, 0u) << name;
      EXPECT_LT(p.row_slice_count, p.slice_count) << name;
    }
  }
  EXPECT_GT(pairs_4d, 0);
}

std::vector<SyntheticCase> Cases4D() {
  std::vector<SyntheticCase> out;
  for (const SyntheticCase& c : SyntheticCases()) {
    for (const auto& p : c.pairs) {
      if (p.layout == Layout::k4D) {
        out.push_back(c);
        break;
      }
    }
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Layouts, SliceStoreTest, ::testing::ValuesIn(Cases4D()),
                         [](const auto& info) { return info.param.name; });

TEST(SliceDirPayloadTest, LocatesEitherKindAndRefusesWhatDoesNotFit) {
  rt::PairView p;
  p.slice_rows = 32;
  p.slice_cols = 32;
  p.row_field_bits = 10;
  p.words_per_slice = 16;
  p.row_slice_count = 1000;
  p.slice_count = 1500;
  EXPECT_EQ(rt::SliceDirPayload(p, 0), 0u);
  EXPECT_EQ(rt::SliceDirPayload(p, 7), 7u * 320);           // row 0 field of slice 7
  EXPECT_EQ(rt::SliceDirPayload(p, 1000), rt::kDirBitmap);  // first bitmap, word 0
  EXPECT_EQ(rt::SliceDirPayload(p, 1003), rt::kDirBitmap | 48u);
  // Starts at or past 2^29 (bit or word) do not fit: the directory then
  // uses search entries for them (and a hit entry never has kDirSearch).
  p.row_slice_count = uint64_t{1} << 30;
  p.slice_count = p.row_slice_count + (uint64_t{1} << 26);
  const uint64_t last_fitting = (rt::kDirBitmap - 1) / 320;
  EXPECT_LT(rt::SliceDirPayload(p, last_fitting), uint64_t{rt::kDirBitmap});
  EXPECT_EQ(rt::SliceDirPayload(p, last_fitting + 1), rt::kNoDirPayload);
  EXPECT_EQ(rt::SliceDirPayload(p, p.row_slice_count + (uint64_t{1} << 25)), rt::kNoDirPayload);
  EXPECT_LT(rt::kDirBitmap, rt::kDirSearch);
}

TEST(SliceStoreWriterTest, SameContentSameBytesWhateverTheContentOrder) {
  // Two contents that differ only in how the slices are numbered give
  // files that answer alike; the same content gives the same bytes.
  SyntheticTable s = MakeSyntheticTable(
      2, {8, 4, 8}, {{0, 1, Layout::k4D, {2, 5}, false, true, SliceMark::kCombHalf}}, 5);
  const std::string a = *SerializeTable(s.content);
  EXPECT_EQ(a, *SerializeTable(s.content));
  PairTable& p = s.content.pairs[0];
  const uint32_t n = p.slice_count();
  const uint64_t w = fmt::SliceWords(p.slice_rows, p.slice_cols);
  std::vector<uint64_t> reversed(p.slice_words.size());
  for (uint32_t id = 0; id < n; ++id) {
    std::copy_n(&p.slice_words[id * w], w, &reversed[(n - 1 - id) * w]);
  }
  p.slice_words = reversed;
  for (uint32_t& id : p.slice_of_node) id = n - 1 - id;
  const std::string b = *SerializeTable(s.content);
  std::unique_ptr<rt::Table> ta = Open(a), tb = Open(b);
  ASSERT_NE(ta, nullptr);
  ASSERT_NE(tb, nullptr);
  const rt::PairView& pa = ta->view().pairs[0];
  const rt::PairView& pb = tb->view().pairs[0];
  EXPECT_EQ(pa.row_slice_count, pb.row_slice_count);
  EXPECT_GT(pa.row_slice_count, 0u);
  EXPECT_LT(pa.row_slice_count, pa.slice_count);
  uint32_t cell[6] = {};
  for (uint64_t i = 0; i < 8 * 4 * 8 * 8 * 4 * 8; ++i) {
    uint64_t rest = i;
    for (int j = 5; j >= 0; --j) {
      cell[j] = static_cast<uint32_t>(rest % (j % 3 == 1 ? 4 : 8));
      rest /= (j % 3 == 1 ? 4 : 8);
    }
    ASSERT_EQ(rt::CellCollides(pa, cell), rt::CellCollides(pb, cell)) << i;
    ASSERT_EQ(rt::CellCollides(pa, cell), s.truths[0].At(cell)) << i;
  }
}

TEST(SliceStoreWriterTest, RefusesSlicePaddingBits) {
  // 4 x 4 slices: 16 bits of 64, so bit 63 of each word is padding.
  SyntheticTable s =
      MakeSyntheticTable(2, {4, 4, 4}, {{0, 1, Layout::k4D, {2, 5}, false, true}}, 3);
  s.content.pairs[0].slice_words[0] |= uint64_t{1} << 63;
  Result<std::string> bytes = SerializeTable(s.content);
  ASSERT_FALSE(bytes.ok());
  EXPECT_NE(bytes.status().message().find("padding"), std::string::npos)
      << bytes.status().ToString();
}

}  // namespace
}  // namespace ctab::testing
