// Every layout and fold answers exactly as the brute-force truth it was
// encoded from: every 6D cell of every pair is queried (at a random point
// of the cell, and at cell edges), through the C API on a table written by
// SerializeTable and opened with ctab_open_memory.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "ctab/ctab.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

using Case = SyntheticCase;

class QueryTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    const Case& c = GetParam();
    table_ = MakeSyntheticTable(c.robots, c.grid, c.pairs, 42, c.blobs, c.noise);
    for (const PairTruth& t : table_.truths) {
      ASSERT_GT(t.count(), 0u);
      ASSERT_LT(t.count(), t.size());
    }
    Result<std::string> bytes = SerializeTable(table_.content);
    ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
    bytes_ = *bytes;
    ASSERT_EQ(ctab_open_memory(bytes_.data(), bytes_.size(), &t_), 0) << ctab_last_error_detail();
  }
  void TearDown() override { ctab_close(t_); }

  SyntheticTable table_;
  std::string bytes_;
  ctab_table* t_ = nullptr;
};

TEST_P(QueryTest, EveryCellOfEveryPairMatchesTheTruth) {
  SplitMix rng(7);
  const TableContent& c = table_.content;
  const int robots = static_cast<int>(c.robots.size());
  std::vector<double> tcp(3 * robots);
  uint64_t checked = 0, colliding = 0;
  for (size_t k = 0; k < c.pairs.size(); ++k) {
    const PairTable& p = c.pairs[k];
    const PairTruth& truth = table_.truths[k];
    const auto& n = truth.cells();
    uint32_t cell[6];
    for (uint64_t i = 0; i < truth.size(); ++i) {
      uint64_t rest = i;
      for (int j = 5; j >= 0; --j) {
        cell[j] = static_cast<uint32_t>(rest % n[j]);
        rest /= n[j];
      }
      for (int r = 0; r < robots; ++r) {
        for (int a = 0; a < 3; ++a) {
          const AxisGrid g = GridOf(c, r, a);
          tcp[3 * r + a] = PointInCell(g, rng.Below(g.cells), rng.Uniform());
        }
      }
      for (int j = 0; j < 6; ++j) {
        const int r = static_cast<int>(j < 3 ? p.robot_a : p.robot_b);
        const AxisGrid g = GridOf(c, r, j % 3);
        // Mostly inside the cell; every 8th query on its lower edge, where
        // CellOf's rounding decides (the reference uses CellOf too).
        const double u = (i % 8 == 3) ? 0.0 : rng.Uniform();
        tcp[3 * r + j % 3] = PointInCell(g, cell[j], u);
      }
      const uint64_t want = ReferenceMask(table_, tcp.data());
      uint64_t got = ~uint64_t{0};
      const int rc = ctab_query(t_, tcp.data(), &got);
      ASSERT_EQ(rc, want ? CTAB_COLLISION : CTAB_FREE) << "pair " << k << " cell index " << i;
      ASSERT_EQ(got, want) << "pair " << k << " cell index " << i;
      ASSERT_EQ(ctab_query(t_, tcp.data(), nullptr), rc);
      ++checked;
      colliding += (want >> k) & 1;
    }
  }
  EXPECT_GT(colliding, 0u);
  EXPECT_LT(colliding, checked);
}

TEST_P(QueryTest, WorkspaceEdgesNaNAndNull) {
  const TableContent& c = table_.content;
  const int robots = static_cast<int>(c.robots.size());
  std::vector<double> tcp(3 * robots);
  for (int r = 0; r < robots; ++r) {
    for (int a = 0; a < 3; ++a) tcp[3 * r + a] = c.robots[r].workspace_max[a];  // on max: inside
  }
  uint64_t mask = 99;
  int rc = ctab_query(t_, tcp.data(), &mask);
  EXPECT_TRUE(rc == CTAB_FREE || rc == CTAB_COLLISION);
  EXPECT_EQ(mask, ReferenceMask(table_, tcp.data()));
  tcp[1] = std::nextafter(c.robots[0].workspace_max[1], 1e9);
  EXPECT_EQ(ctab_query(t_, tcp.data(), &mask), CTAB_E_OUTSIDE);
  EXPECT_EQ(mask, 0u);
  tcp[1] = std::nextafter(c.robots[0].workspace_min[1], -1e9);
  EXPECT_EQ(ctab_query(t_, tcp.data(), &mask), CTAB_E_OUTSIDE);
  // NaN anywhere wins over outside elsewhere.
  tcp[3 * robots - 1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ctab_query(t_, tcp.data(), &mask), CTAB_E_INVALID);
  tcp[3 * robots - 1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ctab_query(t_, tcp.data(), nullptr), CTAB_E_INVALID);
  EXPECT_EQ(ctab_query(t_, nullptr, &mask), CTAB_E_INVALID);
  EXPECT_EQ(ctab_query(nullptr, tcp.data(), &mask), CTAB_E_INVALID);
}

TEST_P(QueryTest, BatchEqualsSingleQueries) {
  SplitMix rng(11);
  const TableContent& c = table_.content;
  const int robots = static_cast<int>(c.robots.size());
  const size_t n = 5003;  // not a multiple of the batch block
  std::vector<double> tcp(n * 3 * robots);
  for (size_t i = 0; i < n; ++i) {
    for (int r = 0; r < robots; ++r) {
      for (int a = 0; a < 3; ++a) {
        const double lo = c.robots[r].workspace_min[a], hi = c.robots[r].workspace_max[a];
        // 2 % of the coordinates a little outside, a few NaN.
        double v = lo + (hi - lo) * (rng.Uniform() * 1.02 - 0.01);
        if (rng.Below(1000) == 0) v = std::numeric_limits<double>::quiet_NaN();
        tcp[(i * robots + r) * 3 + a] = v;
      }
    }
  }
  std::vector<int> results(n, 77);
  std::vector<uint64_t> masks(n, 77);
  ASSERT_EQ(ctab_query_batch(t_, n, tcp.data(), results.data(), masks.data()), 0);
  int outside = 0, invalid = 0;
  for (size_t i = 0; i < n; ++i) {
    uint64_t m;
    const int rc = ctab_query(t_, tcp.data() + i * 3 * robots, &m);
    ASSERT_EQ(results[i], rc) << i;
    ASSERT_EQ(masks[i], m) << i;
    outside += rc == CTAB_E_OUTSIDE;
    invalid += rc == CTAB_E_INVALID;
  }
  EXPECT_GT(outside, 0);
  EXPECT_GT(invalid, 0);
  std::vector<int> results2(n, 77);
  ASSERT_EQ(ctab_query_batch(t_, n, tcp.data(), results2.data(), nullptr), 0);
  EXPECT_EQ(results2, results);
  EXPECT_EQ(ctab_query_batch(t_, n, nullptr, results.data(), nullptr), CTAB_E_INVALID);
  EXPECT_EQ(ctab_query_batch(t_, 0, nullptr, results.data(), nullptr), 0);
}

TEST_P(QueryTest, Accessors) {
  const TableContent& c = table_.content;
  EXPECT_EQ(ctab_robot_count(t_), static_cast<int>(c.robots.size()));
  EXPECT_EQ(ctab_pair_count(t_), static_cast<int>(c.pairs.size()));
  EXPECT_STREQ(ctab_cell_name(t_), "synthetic");
  EXPECT_STREQ(ctab_robot_name(t_, 1), "r1");
  EXPECT_EQ(ctab_robot_name(t_, 99), nullptr);
  int a = -1, b = -1;
  ASSERT_EQ(ctab_pair_robots(t_, 0, &a, &b), 0);
  EXPECT_EQ(a, static_cast<int>(c.pairs[0].robot_a));
  EXPECT_EQ(b, static_cast<int>(c.pairs[0].robot_b));
  EXPECT_EQ(ctab_pair_robots(t_, 64, &a, &b), CTAB_E_RANGE);
  double lo[3], hi[3];
  ASSERT_EQ(ctab_robot_workspace(t_, 0, lo, hi), 0);
  EXPECT_EQ(lo[0], c.robots[0].workspace_min[0]);
  EXPECT_EQ(hi[2], c.robots[0].workspace_max[2]);
  uint32_t g[3];
  ASSERT_EQ(ctab_grid(t_, g), 0);
  EXPECT_EQ(g[0], c.grid[0]);
}

// The content hash ignores the build time; the bytes do not.
TEST_P(QueryTest, ContentHashExcludesBuildTime) {
  TableContent later = table_.content;
  later.build_time_unix += 3600;
  Result<std::string> other = SerializeTable(later);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(*other, bytes_);
  ctab_table* t2 = nullptr;
  ASSERT_EQ(ctab_open_memory(other->data(), other->size(), &t2), 0);
  EXPECT_EQ(ctab_content_hash(t2), ctab_content_hash(t_));
  ctab_close(t2);
  TableContent changed = table_.content;
  changed.config_hash ^= 1;
  Result<std::string> third = SerializeTable(changed);
  ASSERT_TRUE(third.ok());
  ASSERT_EQ(ctab_open_memory(third->data(), third->size(), &t2), 0);
  EXPECT_NE(ctab_content_hash(t2), ctab_content_hash(t_));
  ctab_close(t2);
}

INSTANTIATE_TEST_SUITE_P(Layouts, QueryTest, ::testing::ValuesIn(SyntheticCases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace ctab::testing

namespace ctab::testing {
namespace {

// A file of more than 2 MiB goes through the huge-page copy in ctab_open
// (file_bytes.cc); it must answer like the memory-opened table and the truth.
TEST(LargeTableTest, FileOpenedThroughHugePageCopyAnswersTheTruth) {
  SyntheticTable s = MakeSyntheticTable(2, {16, 16, 8},
                                        {{0, 1, Layout::k6D, {2, 5}, false, /*condense=*/false}}, 21);
  Result<std::string> bytes = SerializeTable(s.content);
  ASSERT_TRUE(bytes.ok());
  ASSERT_GT(bytes->size(), size_t{2} << 20);
  const std::string path = ::testing::TempDir() + "ctab_large_" + std::to_string(::getpid()) + ".ctab";
  ASSERT_TRUE(WriteFileAtomically(path, *bytes).ok());
  ctab_table* file = nullptr;
  ASSERT_EQ(ctab_open(path.c_str(), &file), 0) << ctab_last_error_detail();
  SplitMix rng(3);
  double tcp[6];
  int collisions = 0;
  for (int i = 0; i < 200000; ++i) {
    for (int j = 0; j < 6; ++j) {
      const AxisGrid g = GridOf(s.content, j / 3, j % 3);
      tcp[j] = g.min + (g.max - g.min) * rng.Uniform();
    }
    uint64_t m;
    const int rc = ctab_query(file, tcp, &m);
    ASSERT_EQ(m, ReferenceMask(s, tcp)) << i;
    collisions += rc == CTAB_COLLISION;
  }
  EXPECT_GT(collisions, 0);
  ctab_close(file);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ctab::testing

namespace ctab::testing {
namespace {

// The two-robot fast path maps coordinates with packed SSE2 arithmetic
// (table.cc AxisCells6); it must give AxisGrid::CellOf's cells and
// Contains' inside/outside exactly, above all on cell edges and one ulp
// either side, where rounding decides.
TEST(CellMappingTest, TwoRobotFastPathMatchesCellOfOnEdgesAndUlps) {
  SyntheticTable s = MakeSyntheticTable(2, {8, 4, 16}, {{0, 1, Layout::k6D, {2, 5}, false, true}}, 5);
  Result<std::string> bytes = SerializeTable(s.content);
  ASSERT_TRUE(bytes.ok());
  ctab_table* t = nullptr;
  ASSERT_EQ(ctab_open_memory(bytes->data(), bytes->size(), &t), 0) << ctab_last_error_detail();
  SplitMix rng(17);
  double tcp[6];
  int outside = 0, colliding = 0;
  for (int i = 0; i < 300000; ++i) {
    bool in = true;
    for (int j = 0; j < 6; ++j) {
      const AxisGrid g = GridOf(s.content, j / 3, j % 3);
      const uint32_t cell = rng.Below(g.cells + 1);  // cells: the max edge
      const double edge = cell == g.cells ? g.max : g.lower(cell);
      switch (rng.Below(4)) {
        case 0: tcp[j] = edge; break;
        case 1: tcp[j] = std::nextafter(edge, -1e9); break;
        case 2: tcp[j] = std::nextafter(edge, 1e9); break;
        default: tcp[j] = g.min + (g.max - g.min) * rng.Uniform();
      }
      in = in && g.Contains(tcp[j]);
    }
    uint64_t got = 99;
    const int rc = ctab_query(t, tcp, &got);
    if (!in) {
      ASSERT_EQ(rc, CTAB_E_OUTSIDE) << i;
      ++outside;
      continue;
    }
    const uint64_t want = ReferenceMask(s, tcp);
    ASSERT_EQ(got, want) << i;
    ASSERT_EQ(rc, want ? CTAB_COLLISION : CTAB_FREE) << i;
    colliding += rc == CTAB_COLLISION;
  }
  EXPECT_GT(outside, 0);
  EXPECT_GT(colliding, 0);
  ctab_close(t);
}

}  // namespace
}  // namespace ctab::testing
