// The motion walk's coarse map (runtime/src/motion_coarse.h): on synthetic
// tables of every layout and fold (4D with both slice kinds), every
// not-free cell lies in a set coarse cell at every level (the property the
// walk's jump rests on), some coarse cells are clear (so the jump is
// exercised), and a build that forgets the fold's reflection is caught.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "runtime/src/motion_coarse.h"
#include "runtime/src/pair_lookup.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

struct CoarseCase {
  std::string name;
  std::array<uint32_t, 3> grid;
  PairSpec spec;
};
void PrintTo(const CoarseCase& c, std::ostream* os) { *os << c.name; }

class CoarseMapTest : public ::testing::TestWithParam<CoarseCase> {};

// Not-free cells (CellCollides, the query's own lookup) whose coarse cell
// at some level is clear.
uint64_t Violations(const rt::PairView& p, const rt::CoarseMap& m, const std::array<uint32_t, 3>& g,
                    uint64_t* not_free) {
  uint64_t bad = 0;
  *not_free = 0;
  uint32_t c[6] = {};
  while (true) {
    if (rt::CellCollides(p, c)) {
      ++*not_free;
      for (int l = 0; l < m.levels; ++l) bad += m.level[l].Free(c);
    }
    int j = 0;
    for (; j < 6; ++j) {
      if (++c[j] < g[j % 3]) break;
      c[j] = 0;
    }
    if (j == 6) return bad;
  }
}

// Clear coarse cells of a level (over its whole bit range).
uint64_t ClearCells(const rt::CoarseLevel& l) {
  uint64_t cells = 1;
  for (int j = 0; j < 6; ++j) {
    const uint32_t n = j == 0 ? static_cast<uint32_t>(l.bits.size() * 64 / l.stride[0])
                              : l.stride[j - 1] / l.stride[j];
    cells *= n;
  }
  uint64_t clear = 0;
  for (uint64_t i = 0; i < cells; ++i) clear += !((l.bits[i >> 6] >> (i & 63)) & 1u);
  return clear;
}

// Clear cells of level kClearanceLevel whose clearance box (every cell
// within Chebyshev distance r, clipped to the level's grid) holds a set
// cell: a 6D prefix sum of the set cells, each box summed by
// inclusion-exclusion over its 64 corners. *clear_wide: clear cells with
// r > 0 (boxes larger than the cell).
uint64_t ClearanceViolations(const rt::CoarseMap& m, uint64_t* clear_wide) {
  const rt::CoarseLevel& l = m.level[rt::kClearanceLevel];
  int64_t n[6];
  for (int j = 0; j < 6; ++j) n[j] = std::max<int64_t>(1, m.cells[j] >> l.shift[j]);
  int64_t count = 1;
  for (int j = 0; j < 6; ++j) count *= n[j];
  // sum[i]: set cells at or below cell i on every axis (i in bit order).
  std::vector<int64_t> sum(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i) sum[i] = (l.bits[i >> 6] >> (i & 63)) & 1u;
  for (int j = 0; j < 6; ++j) {
    for (int64_t i = 0; i < count; ++i) {
      if ((i / l.stride[j]) % n[j] != 0) sum[i] += sum[i - l.stride[j]];
    }
  }
  uint64_t bad = 0;
  *clear_wide = 0;
  for (int64_t i = 0; i < count; ++i) {
    const int r = m.clearance[i];
    const bool set = (l.bits[i >> 6] >> (i & 63)) & 1u;
    if (set != (r < 0)) ++bad;  // -1 exactly for the set cells
    if (r < 0) continue;
    *clear_wide += r > 0;
    int64_t lo[6], hi[6];
    for (int j = 0; j < 6; ++j) {
      const int64_t q = (i / l.stride[j]) % n[j];
      lo[j] = std::max<int64_t>(q - r, 0);
      hi[j] = std::min<int64_t>(q + r, n[j] - 1);
    }
    int64_t inside = 0;
    for (int corner = 0; corner < 64; ++corner) {
      int64_t idx = 0;
      bool empty = false;
      for (int j = 0; j < 6; ++j) {
        const int64_t x = (corner >> j) & 1 ? hi[j] : lo[j] - 1;
        if (x < 0) empty = true;
        idx += x * l.stride[j];
      }
      // Sign (-1)^(axes at lo - 1) = (-1)^(6 - axes at hi).
      if (!empty) inside += (std::popcount(static_cast<unsigned>(corner)) % 2 == 0 ? 1 : -1) * sum[idx];
    }
    if (inside != 0) ++bad;
  }
  return bad;
}

TEST_P(CoarseMapTest, EveryNotFreeCellIsInASetCoarseCell) {
  const CoarseCase& cs = GetParam();
  SyntheticTable s = MakeSyntheticTable(2, cs.grid, {cs.spec}, 91, 3, 20);
  const std::string bytes = *SerializeTable(s.content);
  std::unique_ptr<rt::Table> t;
  std::string detail;
  ASSERT_EQ(rt::Table::OpenMemory(bytes.data(), bytes.size(), &t, &detail), 0) << detail;
  const rt::PairView& p = t->view().pairs[0];
  rt::CoarseMap m;
  ASSERT_TRUE(rt::BuildCoarseMap(p, &m));
  ASSERT_EQ(m.levels, rt::kCoarseLevels);
  uint64_t not_free = 0;
  EXPECT_EQ(Violations(p, m, cs.grid, &not_free), 0u);
  EXPECT_GT(not_free, 100u);
  // The finest two levels have clear cells: the walk jumps there.
  const uint64_t clear2 = ClearCells(m.level[2]), clear3 = ClearCells(m.level[3]);
  EXPECT_GT(clear2, 0u);
  EXPECT_GT(clear3, clear2);
  std::printf("%s: %llu not-free cells; clear coarse cells %llu (level 2), %llu (level 3)\n",
              cs.name.c_str(), static_cast<unsigned long long>(not_free),
              static_cast<unsigned long long>(clear2), static_cast<unsigned long long>(clear3));
  // The clearance boxes hold only clear cells of their level (which, by
  // the check above, hold only free cells), and some are larger than one
  // coarse cell, so the walk's box jump is exercised.
  uint64_t clear_wide = 0;
  EXPECT_EQ(ClearanceViolations(m, &clear_wide), 0u);
  EXPECT_GT(clear_wide, 0u);
  // The walk jumps from the levels whose coarse cells span at least
  // kMinJumpCells fine cells (or the whole axis) on every axis, and from
  // no other: the levels are coarsest first, so those are a prefix.
  EXPECT_GT(m.jump_levels, 0);
  for (int l = 0; l < m.levels; ++l) {
    bool wide = true;
    for (int j = 0; j < 6; ++j) {
      const uint32_t span = uint32_t{1} << m.level[l].shift[j];
      wide &= span >= rt::kMinJumpCells || span >= m.cells[j];
    }
    EXPECT_EQ(l < m.jump_levels, wide) << "level " << l;
  }
  // Negative control: a clearance one cell too far reaches a set cell.
  rt::CoarseMap too_far;
  ASSERT_TRUE(rt::BuildCoarseMap(p, &too_far, rt::CoarseBuild::kClearanceOneTooFar));
  EXPECT_GT(ClearanceViolations(too_far, &clear_wide), 0u);
  // Negative control: without the reflection a folded pair's map misses
  // the reflected cells.
  if (cs.spec.folded) {
    rt::CoarseMap dropped;
    ASSERT_TRUE(rt::BuildCoarseMap(p, &dropped, rt::CoarseBuild::kDropReflection));
    EXPECT_GT(Violations(p, dropped, cs.grid, &not_free), 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, CoarseMapTest,
    ::testing::Values(
        CoarseCase{"6d", {32, 8, 8}, {0, 1, Layout::k6D, {2, 5}, false, true}},
        CoarseCase{"6d_folded", {16, 16, 8}, {0, 1, Layout::k6D, {2, 5}, true, true}},
        CoarseCase{"5d_folded", {16, 16, 8}, {0, 1, Layout::k5D, {5, 0}, true, true}},
        CoarseCase{"4d_folded", {16, 16, 8}, {0, 1, Layout::k4D, {2, 5}, true, true}},
        CoarseCase{"4d_bitmap_slices",
                   {32, 8, 8},
                   {0, 1, Layout::k4D, {2, 5}, false, true, SliceMark::kCombAll}},
        CoarseCase{"4d_uncondensed", {16, 16, 8}, {0, 1, Layout::k4D, {0, 4}, true, false}}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace ctab::testing
