// ctab.hpp: RAII, move-only ownership, errors with messages, queries.
#include "ctab/ctab.hpp"

#include <gtest/gtest.h>

#include <type_traits>
#include <vector>

#include "common/format/table_writer.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

static_assert(!std::is_copy_constructible_v<ctab::Table>);
static_assert(std::is_nothrow_move_constructible_v<ctab::Table>);

TEST(CppWrapperTest, OpenQueryMoveAndErrors) {
  SyntheticTable s = MakeSyntheticTable(2, {8, 4, 8}, {{0, 1, Layout::k5D, {5, 0}, false, true}}, 3);
  const std::string bytes = *SerializeTable(s.content);
  ctab::Table table;
  EXPECT_FALSE(table.is_open());
  ctab::OpenError err;
  ASSERT_TRUE(ctab::Table::OpenMemory(bytes.data(), bytes.size(), &table, &err)) << err.message;
  EXPECT_EQ(table.robot_count(), 2);
  EXPECT_EQ(table.cell_name(), "synthetic");
  EXPECT_EQ(table.robot_name(1), "r1");

  SplitMix rng(4);
  std::vector<double> tcp(6 * 100);
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 6; ++j) {
      const AxisGrid g = GridOf(s.content, j / 3, j % 3);
      tcp[6 * i + j] = g.min + (g.max - g.min) * rng.Uniform();
    }
  }
  std::vector<int> results(100);
  std::vector<uint64_t> masks(100);
  ASSERT_TRUE(table.QueryBatch(tcp, results, masks));
  EXPECT_FALSE(table.QueryBatch(std::span<const double>(tcp).first(7), results));
  int collisions = 0;
  for (int i = 0; i < 100; ++i) {
    const ctab::Answer a = table.Query(&tcp[6 * i]);
    EXPECT_EQ(static_cast<int>(a.result), results[i]);
    EXPECT_EQ(a.pairs, masks[i]);
    EXPECT_EQ(a.pairs, ReferenceMask(s, &tcp[6 * i]));
    collisions += a.collision();
    EXPECT_EQ(table.MotionQuery(&tcp[6 * i], &tcp[6 * i]).result, a.result);
  }
  EXPECT_GT(collisions, 0);

  ctab::Table moved(std::move(table));
  EXPECT_FALSE(table.is_open());  // NOLINT: moved-from state is specified (closed)
  EXPECT_TRUE(moved.is_open());
  EXPECT_EQ(table.Query(&tcp[0]).result, ctab::QueryResult::kInvalid);
  table = std::move(moved);
  EXPECT_TRUE(table.is_open());

  ctab::Table other;
  std::string bad = bytes;
  bad[100] ^= 1;
  EXPECT_FALSE(ctab::Table::OpenMemory(bad.data(), bad.size(), &other, &err));
  EXPECT_EQ(err.code, CTAB_E_CHECKSUM);
  EXPECT_NE(err.message.find("checksum"), std::string::npos);
  EXPECT_FALSE(other.is_open());
  EXPECT_FALSE(ctab::Table::Open("/nonexistent.ctab", &other, &err));
  EXPECT_EQ(err.code, CTAB_E_IO);
}

}  // namespace
}  // namespace ctab::testing
