// ctab_query_motion: corners (a segment that touches a colliding cell only
// at a corner or edge must report it), and random segments against two
// references that share no code with the supercover walk: dense sampling
// and the midpoints between all sorted crossing times. Whenever a reference
// finds a colliding cell of a pair, the motion query must report that pair.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "ctab/ctab.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

// Two robots with workspace [0, 8]^3 and 8 cells per axis: cell j is [j, j+1)
// exactly, so corners are hit exactly in floating point.
struct CornerTable {
  ctab_table* t = nullptr;
  std::string bytes;
  explicit CornerTable(const std::vector<std::array<uint32_t, 6>>& colliding,
                       Layout layout = Layout::k6D, std::array<uint8_t, 2> split = {2, 5}) {
    TableContent c;
    c.cell = "corner";
    c.grid = {8, 8, 8};
    c.builder_version = "test";
    for (int r = 0; r < 2; ++r) c.robots.push_back({"r" + std::to_string(r), {0, 0, 0}, {8, 8, 8}});
    PairTruth truth(c.grid, 1, 0, 0, false);
    for (const auto& cell : colliding) truth.Set(cell.data(), true);
    c.pairs.push_back(EncodePair(truth, c.grid, {0, 1, layout, split, false, true}));
    bytes = *SerializeTable(c);
    EXPECT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &t), 0) << ctab_last_error_detail();
  }
  ~CornerTable() { ctab_close(t); }
};

struct CornerCase {
  std::string name;
  std::array<uint32_t, 6> colliding;
  std::array<double, 6> from, to;
  int expect;
};

void PrintTo(const CornerCase& c, std::ostream* os) { *os << c.name; }

class CornerTest : public ::testing::TestWithParam<CornerCase> {};

TEST_P(CornerTest, Motion) {
  const CornerCase& c = GetParam();
  for (Layout layout : {Layout::k6D, Layout::k5D, Layout::k4D}) {
    CornerTable table({c.colliding}, layout, layout == Layout::k5D ? std::array<uint8_t, 2>{0, 0}
                                                                   : std::array<uint8_t, 2>{1, 3});
    uint64_t mask = 7;
    EXPECT_EQ(ctab_query_motion(table.t, c.from.data(), c.to.data(), &mask), c.expect)
        << "layout " << LayoutDims(layout);
    EXPECT_EQ(mask, c.expect == CTAB_COLLISION ? 1u : 0u);
    // Reversed motion: the same cells.
    EXPECT_EQ(ctab_query_motion(table.t, c.to.data(), c.from.data(), nullptr), c.expect);
    // Neither endpoint is in the colliding cell: the point queries say free.
    EXPECT_EQ(ctab_query(table.t, c.from.data(), nullptr), CTAB_FREE);
    EXPECT_EQ(ctab_query(table.t, c.to.data(), nullptr), CTAB_FREE);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corners, CornerTest,
    ::testing::Values(
        // a.x + a.y = 6 passes the grid point (3, 3): cell (2, 2) only at its corner.
        CornerCase{"two_axis_corner_low", {2, 2, 4, 4, 4, 4},
                   {2.5, 3.5, 4.5, 4.5, 4.5, 4.5}, {3.5, 2.5, 4.5, 4.5, 4.5, 4.5}, CTAB_COLLISION},
        CornerCase{"two_axis_corner_high", {3, 3, 4, 4, 4, 4},
                   {2.5, 3.5, 4.5, 4.5, 4.5, 4.5}, {3.5, 2.5, 4.5, 4.5, 4.5, 4.5}, CTAB_COLLISION},
        CornerCase{"two_axis_near_miss", {2, 2, 4, 4, 4, 4},
                   {2.5, 3.6, 4.5, 4.5, 4.5, 4.5}, {3.6, 2.5, 4.5, 4.5, 4.5, 4.5}, CTAB_FREE},
        // All three axes of robot a cross 3 at t = 0.5.
        CornerCase{"three_axis_corner", {2, 2, 2, 4, 4, 4},
                   {3.5, 2.5, 3.5, 4.5, 4.5, 4.5}, {2.5, 3.5, 2.5, 4.5, 4.5, 4.5}, CTAB_COLLISION},
        // One axis of each robot crosses at the same instant.
        CornerCase{"cross_robot_corner", {2, 4, 4, 4, 3, 4},
                   {2.5, 4.5, 4.5, 4.5, 4.5, 4.5}, {3.5, 4.5, 4.5, 4.5, 3.5, 4.5}, CTAB_COLLISION},
        // Six axes at once: the grid point (3, ..., 3) touches 64 cells.
        CornerCase{"six_axis_corner", {2, 2, 2, 2, 2, 2},
                   {2.5, 3.5, 2.5, 3.5, 2.5, 3.5}, {3.5, 2.5, 3.5, 2.5, 3.5, 2.5}, CTAB_COLLISION},
        // Along a boundary plane (a.y = 3 exactly, not crossing it): every
        // point has CellOf a.y = 3, and the builder's closed cell 3 covers
        // the plane, so cell a.y = 2 is not needed; the walk does not add it.
        CornerCase{"along_boundary_plane", {4, 2, 4, 4, 4, 4},
                   {1.5, 3.0, 4.5, 4.5, 4.5, 4.5}, {6.5, 3.0, 4.5, 4.5, 4.5, 4.5}, CTAB_FREE},
        CornerCase{"along_boundary_plane_own_side", {4, 3, 4, 4, 4, 4},
                   {1.5, 3.0, 4.5, 4.5, 4.5, 4.5}, {6.5, 3.0, 4.5, 4.5, 4.5, 4.5}, CTAB_COLLISION},
        CornerCase{"long_miss", {0, 0, 0, 7, 7, 7},
                   {0.5, 7.5, 0.5, 0.5, 0.5, 7.5}, {7.5, 0.5, 7.5, 7.5, 7.5, 0.5}, CTAB_FREE}),
    [](const auto& info) { return info.param.name; });

TEST(MotionTest, OutsideAndInvalid) {
  CornerTable table({{1, 1, 1, 1, 1, 1}});
  const double in[6] = {1, 1, 1, 1, 1, 1}, out[6] = {1, 1, 1, 1, 1, 8.5};
  double nan[6] = {1, 1, 1, 1, 1, 1};
  nan[2] = std::nan("");
  uint64_t mask = 5;
  EXPECT_EQ(ctab_query_motion(table.t, in, out, &mask), CTAB_E_OUTSIDE);
  EXPECT_EQ(mask, 0u);
  EXPECT_EQ(ctab_query_motion(table.t, out, in, &mask), CTAB_E_OUTSIDE);
  EXPECT_EQ(ctab_query_motion(table.t, nan, out, &mask), CTAB_E_INVALID);
  EXPECT_EQ(ctab_query_motion(table.t, nullptr, in, &mask), CTAB_E_INVALID);
  EXPECT_EQ(ctab_query_motion(nullptr, in, in, &mask), CTAB_E_INVALID);
  EXPECT_EQ(ctab_query_motion(table.t, in, in, &mask), CTAB_COLLISION);
}

struct RandomCase {
  std::string name;
  std::array<uint32_t, 3> grid;
  std::vector<PairSpec> pairs;
  int robots;
};
void PrintTo(const RandomCase& c, std::ostream* os) { *os << c.name; }

class RandomMotionTest : public ::testing::TestWithParam<RandomCase> {};

// Cells of the segment at parameter t, per pair, by CellOf (the contract).
uint64_t MaskAt(const SyntheticTable& s, const double* from, const double* to, double t,
                std::vector<double>* buf) {
  for (size_t i = 0; i < buf->size(); ++i) (*buf)[i] = from[i] + t * (to[i] - from[i]);
  return ReferenceMask(s, buf->data());
}

TEST_P(RandomMotionTest, NeverFreeWhereAReferenceFindsACollidingCell) {
  const RandomCase& rc = GetParam();
  SyntheticTable s = MakeSyntheticTable(rc.robots, rc.grid, rc.pairs, 77, 5, 30);
  const std::string bytes = *SerializeTable(s.content);
  ctab_table* t = nullptr;
  ASSERT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &t), 0) << ctab_last_error_detail();
  SplitMix rng(5);
  const size_t dims = 3 * rc.robots;
  std::vector<double> from(dims), to(dims), buf(dims);
  int reported = 0, ref_hits = 0, extra = 0;
  for (int m = 0; m < 1500; ++m) {
    for (int r = 0; r < rc.robots; ++r) {
      for (int a = 0; a < 3; ++a) {
        const AxisGrid g = GridOf(s.content, r, a);
        from[3 * r + a] = g.min + (g.max - g.min) * rng.Uniform();
        // Short motions (a cell or two) half of the time, long ones otherwise.
        const double span = (m % 2 ? 0.3 : 2.5 / g.cells) * (g.max - g.min);
        to[3 * r + a] = std::clamp(from[3 * r + a] + span * (2 * rng.Uniform() - 1), g.min, g.max);
      }
    }
    uint64_t got = 0;
    const int res = ctab_query_motion(t, from.data(), to.data(), &got);
    ASSERT_TRUE(res == CTAB_FREE || res == CTAB_COLLISION);
    ASSERT_EQ(res == CTAB_COLLISION, got != 0);
    // Reference 1: dense sampling, 1000 steps, both ends included.
    uint64_t ref = 0;
    for (int k = 0; k <= 1000; ++k) ref |= MaskAt(s, from.data(), to.data(), k / 1000.0, &buf);
    // Reference 2: the midpoints between consecutive crossing times of all
    // axes (each open piece of the segment lies in one cell).
    std::vector<double> times = {0, 1};
    for (size_t i = 0; i < dims; ++i) {
      const AxisGrid g = GridOf(s.content, static_cast<int>(i / 3), static_cast<int>(i % 3));
      for (uint32_t j = 1; j < g.cells; ++j) {
        const double b = g.lower(j);
        if ((from[i] - b) * (to[i] - b) < 0) times.push_back((b - from[i]) / (to[i] - from[i]));
      }
    }
    std::sort(times.begin(), times.end());
    for (size_t k = 0; k + 1 < times.size(); ++k) {
      ref |= MaskAt(s, from.data(), to.data(), 0.5 * (times[k] + times[k + 1]), &buf);
    }
    if ((got & ref) != ref) {
      std::string where;
      char b[40];
      for (size_t i = 0; i < dims; ++i) {
        std::snprintf(b, sizeof b, " %.17g", from[i]);
        where += b;
      }
      where += " ->";
      for (size_t i = 0; i < dims; ++i) {
        std::snprintf(b, sizeof b, " %.17g", to[i]);
        where += b;
      }
      ADD_FAILURE() << "motion " << m << ": the walk missed a colliding cell:" << where;
      break;
    }
    reported += got != 0;
    ref_hits += ref != 0;
    extra += (got & ~ref) != 0;
  }
  EXPECT_GT(ref_hits, 50);
  EXPECT_LT(ref_hits, 1500);
  // The walk adds cells only at (near-)simultaneous crossings; it is not a
  // box around the segment.
  EXPECT_LT(extra, 150);
  ctab_close(t);
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, RandomMotionTest,
    ::testing::Values(
        RandomCase{"6d", {8, 4, 8}, {{0, 1, Layout::k6D, {2, 5}, false, true}}, 2},
        RandomCase{"5d_folded", {8, 8, 4}, {{0, 1, Layout::k5D, {5, 0}, true, true}}, 2},
        RandomCase{"4d", {8, 4, 8}, {{0, 1, Layout::k4D, {2, 5}, false, true}}, 2},
        // Grids with more than 8 cells on an axis: the walk jumps through
        // clear cells of the coarse map (motion_coarse.h).
        RandomCase{"6d_coarse", {32, 8, 8}, {{0, 1, Layout::k6D, {2, 5}, false, true}}, 2},
        RandomCase{"5d_folded_coarse", {16, 16, 8}, {{0, 1, Layout::k5D, {5, 0}, true, true}}, 2},
        RandomCase{"4d_folded_coarse", {16, 16, 8}, {{0, 1, Layout::k4D, {2, 5}, true, true}}, 2},
        RandomCase{"three_robots",
                   {4, 4, 4},
                   {{0, 1, Layout::k6D, {2, 5}, true, true},
                    {0, 2, Layout::k5D, {2, 0}, false, true},
                    {1, 2, Layout::k4D, {1, 4}, true, true}},
                   3}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace ctab::testing
