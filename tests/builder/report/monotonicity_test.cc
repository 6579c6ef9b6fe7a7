// Tests for builder/report/monotonicity: decoding 6D/5D/4D (folded or not)
// pair tables into the same bitmap, the monotonicity counts on hand-made
// patterns, packing and the compression yardstick.
#include "builder/report/monotonicity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "builder/report/compressed_size.h"
#include "builder/shard/build_api.h"
#include "builder/config/cell_config.h"
#include "common/morton.h"

namespace ctab {
namespace {

using Cell = std::array<uint32_t, 6>;

// Encodes cells as level-0 nodes of `layout` (no condensation: the decoder
// must handle any valid node list, and level-0 nodes are the simplest one).
// Folded: only cells with a.y < n/2 are passed in.
PairTable Encode(const std::vector<Cell>& cells, uint32_t n, Layout layout,
                 std::array<uint8_t, 2> split, bool folded) {
  PairTable p;
  p.layout = layout;
  p.split = split;
  p.folded = folded;
  p.axis_cells = {n, folded ? n / 2 : n, n, n, n, n};
  const int dims = LayoutDims(layout);
  std::array<bool, 6> is_split{};
  for (int s = 0; s < 6 - dims; ++s) is_split[split[s]] = true;
  std::array<int, kMaxMortonAxes> bits{};
  std::vector<int> key;
  for (int a = 0; a < 6; ++a) {
    if (!is_split[a]) {
      bits[key.size()] = Log2Exact(p.axis_cells[a]);
      key.push_back(a);
    }
  }
  const MortonSpace space(dims, bits);
  std::map<uint64_t, std::vector<Cell>> by_code;
  for (const Cell& c : cells) {
    uint32_t idx[6];
    for (size_t j = 0; j < key.size(); ++j) idx[j] = c[key[j]];
    by_code[space.Encode(idx)].push_back(c);
  }
  p.slice_rows = dims == 4 ? p.axis_cells[split[0]] : 0;
  p.slice_cols = dims == 4 ? p.axis_cells[split[1]] : 0;
  const uint32_t w = (p.slice_rows * p.slice_cols + 63) / 64;
  if (dims == 5) p.interval_offsets.push_back(0);
  for (const auto& [code, list] : by_code) {
    p.codes.push_back(code);
    p.levels.push_back(0);
    if (dims == 5) {
      std::vector<uint32_t> v;
      for (const Cell& c : list) v.push_back(c[split[0]]);
      std::sort(v.begin(), v.end());
      for (size_t k = 0; k < v.size();) {
        size_t e = k;
        while (e + 1 < v.size() && v[e + 1] == v[e] + 1) ++e;
        p.intervals.push_back({static_cast<uint16_t>(v[k]), static_cast<uint16_t>(v[e])});
        k = e + 1;
      }
      p.interval_offsets.push_back(static_cast<uint32_t>(p.intervals.size()));
    } else if (dims == 4) {
      std::vector<uint64_t> slice(w, 0);
      for (const Cell& c : list) {
        const uint32_t bit = c[split[0]] * p.slice_cols + c[split[1]];
        slice[bit / 64] |= uint64_t{1} << (bit % 64);
      }
      p.slice_of_node.push_back(static_cast<uint32_t>(p.slice_words.size() / w));
      p.slice_words.insert(p.slice_words.end(), slice.begin(), slice.end());
    }
  }
  return p;
}

std::vector<Cell> RandomCells(uint32_t n, int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Cell> out;
  for (int k = 0; k < count; ++k) {
    Cell c;
    for (auto& v : c) v = rng() % n;
    out.push_back(c);
  }
  return out;
}

PairBitmap Reference(const std::vector<Cell>& cells, uint32_t n) {
  PairBitmap b;
  b.n = {n, n, n, n, n, n};
  b.words.assign((b.cell_count() + 63) / 64, 0);
  for (const Cell& c : cells) b.Set(b.Index(c));
  return b;
}

TEST(DecodePairBitmap, AllLayoutsGiveTheSameCells) {
  const uint32_t n = 4;
  const std::vector<Cell> cells = RandomCells(n, 300, 1);
  const PairBitmap ref = Reference(cells, n);
  struct L {
    const char* name;
    Layout layout;
    std::array<uint8_t, 2> split;
  };
  for (const L& l : {L{"6d", Layout::k6D, {0, 0}}, L{"5d_z'", Layout::k5D, {5, 0}},
                     L{"5d_x", Layout::k5D, {0, 0}}, L{"4d_zz'", Layout::k4D, {2, 5}},
                     L{"4d_yy'", Layout::k4D, {1, 4}}, L{"4d_xz'", Layout::k4D, {0, 5}}}) {
    Result<PairBitmap> b = DecodePairBitmap(Encode(cells, n, l.layout, l.split, false));
    ASSERT_TRUE(b.ok()) << l.name << ": " << b.status().ToString();
    EXPECT_EQ(b.value(), ref) << l.name;
  }
}

TEST(DecodePairBitmap, FoldedHalfUnfoldsToMirroredCells) {
  const uint32_t n = 4;
  std::vector<Cell> half = RandomCells(n, 200, 2);
  for (Cell& c : half) c[1] %= n / 2;
  std::vector<Cell> full = half;
  for (Cell c : half) {
    c[1] = n - 1 - c[1];
    c[4] = n - 1 - c[4];
    full.push_back(c);
  }
  const PairBitmap ref = Reference(full, n);
  for (Layout l : {Layout::k6D, Layout::k5D, Layout::k4D}) {
    Result<PairBitmap> b = DecodePairBitmap(Encode(half, n, l, {2, 5}, true));
    ASSERT_TRUE(b.ok()) << b.status().ToString();
    EXPECT_EQ(b.value(), ref) << LayoutDims(l);
  }
}

TEST(DecodePairBitmap, CondensedNodeCoversItsBox) {
  PairTable p;
  p.layout = Layout::k6D;
  p.axis_cells = {4, 4, 4, 4, 4, 4};
  p.codes = {0};
  p.levels = {1};  // a 2^6-cell box at the origin
  Result<PairBitmap> b = DecodePairBitmap(p);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b.value().Popcount(), 64u);
  EXPECT_TRUE(b.value().Get({1, 1, 1, 1, 1, 1}));
  EXPECT_FALSE(b.value().Get({2, 0, 0, 0, 0, 0}));
}

TEST(DecodePairBitmap, RejectsInconsistentPairs) {
  PairTable p = Encode(RandomCells(4, 20, 3), 4, Layout::k4D, {2, 5}, false);
  p.slice_of_node[0] = 999;
  EXPECT_FALSE(DecodePairBitmap(p).ok());
  PairTable q = Encode(RandomCells(4, 20, 3), 4, Layout::k5D, {5, 0}, false);
  q.intervals[0].last = 9;
  EXPECT_FALSE(DecodePairBitmap(q).ok());
  PairTable r;
  r.layout = Layout::k6D;
  r.axis_cells = {3, 4, 4, 4, 4, 4};
  EXPECT_FALSE(DecodePairBitmap(r).ok());
}

TEST(MeasureMonotonicity, TwoIntervalsOnOneLine) {
  const PairBitmap b = Reference({{0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 2}}, 4);
  const MonotonicityStats m = MeasureMonotonicity(b);
  EXPECT_EQ(m.colliding_cells, 2u);
  EXPECT_EQ(m.lines_nonempty[5], 1u);
  EXPECT_EQ(m.lines_multi[5], 1u);
  for (int a = 0; a < 5; ++a) {
    EXPECT_EQ(m.lines_nonempty[a], 2u) << a;
    EXPECT_EQ(m.lines_multi[a], 0u) << a;
  }
  EXPECT_EQ(m.zz_slices_nonempty, 1u);   // both cells share (x, y, x', y')
  EXPECT_EQ(m.zz_slices_nonconvex, 1u);  // row z = 0 has runs at z' = 0 and 2
  EXPECT_EQ(m.yy_slices_nonempty, 2u);   // different z'
  EXPECT_EQ(m.yy_slices_nonconvex, 0u);
}

TEST(MeasureMonotonicity, LShapeIsOrthoConvexButUShapeIsNot) {
  // In the zz' slice at the origin: an L (convex on every row and column).
  const PairBitmap l = Reference({{0, 0, 0, 0, 0, 0}, {0, 0, 1, 0, 0, 0}, {0, 0, 0, 0, 0, 1}}, 4);
  EXPECT_EQ(MeasureMonotonicity(l).zz_slices_nonconvex, 0u);
  // A U: column z' = 1 has cells at z = 0 and z = 2 only.
  const PairBitmap u = Reference({{0, 0, 0, 0, 0, 0},
                                  {0, 0, 1, 0, 0, 0},
                                  {0, 0, 2, 0, 0, 0},
                                  {0, 0, 0, 0, 0, 1},
                                  {0, 0, 2, 0, 0, 1}},
                                 4);
  const MonotonicityStats m = MeasureMonotonicity(u);
  EXPECT_EQ(m.zz_slices_nonconvex, 1u);
  EXPECT_EQ(m.lines_multi[2], 1u);
}

TEST(PackBitmap, HalfKeepsTheLowAyHalf) {
  const PairBitmap b = Reference({{0, 0, 0, 0, 0, 0}, {0, 3, 0, 0, 0, 0}, {1, 1, 0, 0, 0, 1}}, 4);
  const std::string full = PackBitmap(b, false), half = PackBitmap(b, true);
  EXPECT_EQ(full.size(), 512u);  // 4^6 bits
  EXPECT_EQ(half.size(), full.size() / 2);
  auto ones = [](const std::string& s) {
    int c = 0;
    for (unsigned char ch : s) c += __builtin_popcount(ch);
    return c;
  };
  EXPECT_EQ(ones(full), 3);
  EXPECT_EQ(ones(half), 2);  // (0,3,...) is in the upper half
}

TEST(CompressedSize, XzShrinksZerosAndKeepsNoise) {
  const std::string zeros(1 << 20, '\0');
  Result<uint64_t> z = CompressedSize(zeros, "xz");
  ASSERT_TRUE(z.ok()) << z.status().ToString();
  EXPECT_GT(z.value(), 0u);
  EXPECT_LT(z.value(), 4096u);
  std::mt19937 rng(5);
  std::string noise(1 << 16, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  Result<uint64_t> r = CompressedSize(noise, "xz");
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r.value(), noise.size() * 99 / 100);  // random bytes do not compress
  EXPECT_FALSE(CompressedSize(zeros, "gzip-not-supported").ok());
}

// On real builds: every layout, folded or not, marks
// exactly the same cells at t = 0 (two_delta at 8 cells per axis).
TEST(DecodePairBitmap, AllLayoutsAndFoldingMarkTheSameCellsOnABuild) {
  std::ifstream f(std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml");
  std::stringstream text;
  text << f.rdbuf();
  std::string yaml = text.str();
  const std::string from = "cells: [16, 16, 16]";
  ASSERT_NE(yaml.find(from), std::string::npos);
  yaml.replace(yaml.find(from), from.size(), "cells: [8, 8, 8]");
  Result<CellConfig> config = ParseCellConfig(yaml, "two_delta_8");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  struct V {
    const char* name;
    Layout layout;
    std::vector<int> split;
  };
  const V variants[] = {{"6d", Layout::k6D, {}},
                        {"5d z'", Layout::k5D, {5}},
                        {"5d y", Layout::k5D, {1}},
                        {"4d zz'", Layout::k4D, {2, 5}},
                        {"4d yy'", Layout::k4D, {1, 4}}};
  PairBitmap reference;
  bool have_reference = false, saw_fold = false;
  for (const V& v : variants) {
    for (SymmetryMode sym : {SymmetryMode::kOff, SymmetryMode::kAuto}) {
      BuildOptions o;
      o.table = config.value().table;
      o.table.layout = v.layout;
      o.table.split = v.split;
      o.table.threshold = 0;
      o.table.symmetry = sym;
      Result<TableContent> t = BuildTable(config.value(), o);
      ASSERT_TRUE(t.ok()) << v.name << ": " << t.status().ToString();
      ASSERT_EQ(t.value().pairs.size(), 1u);
      saw_fold |= t.value().pairs[0].folded;
      Result<PairBitmap> b = DecodePairBitmap(t.value().pairs[0]);
      ASSERT_TRUE(b.ok()) << v.name << ": " << b.status().ToString();
      if (!have_reference) {
        reference = b.value();
        have_reference = true;
        ASSERT_GT(reference.Popcount(), 0u);
      }
      EXPECT_EQ(b.value(), reference)
          << v.name << (sym == SymmetryMode::kOff ? " unfolded" : " auto");
    }
  }
  EXPECT_TRUE(saw_fold) << "two_delta is symmetric: symmetry auto should fold";
}

}  // namespace
}  // namespace ctab
