#include "common/grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace ctab {
namespace {

TEST(AxisGridTest, EdgesAndClamp) {
  AxisGrid g(-0.4, 0.4, 16);
  EXPECT_EQ(g.CellOf(-0.4), 0u);
  EXPECT_EQ(g.CellOf(0.4), 15u);  // exactly on max: last cell
  EXPECT_EQ(g.CellOf(0.0), 8u);
  EXPECT_EQ(g.CellOf(-0.001), 7u);
  // Just below an edge may round onto it: the builder's cell padding covers this.
  EXPECT_LE(g.CellOf(std::nextafter(0.0, -1.0)), 8u);
  EXPECT_TRUE(g.Contains(0.4));
  EXPECT_FALSE(g.Contains(std::nextafter(0.4, 1.0)));
  EXPECT_FALSE(g.Contains(std::numeric_limits<double>::quiet_NaN()));
}

// Every point maps to a cell whose [lower, upper] contains it up to rounding
// far below the builder's 1e-9 m cell padding.
TEST(AxisGridTest, CellOfLiesInItsCellUpToRounding) {
  std::mt19937_64 rng(7);
  const double kSlack = 1e-12;
  for (uint32_t n : {2u, 16u, 32u, 1024u}) {
    AxisGrid g(-0.8, -0.55, n);
    std::uniform_real_distribution<double> u(g.min, g.max);
    for (int i = 0; i < 100000; ++i) {
      double p = u(rng);
      uint32_t j = g.CellOf(p);
      ASSERT_LT(j, n);
      ASSERT_GE(p, g.lower(j) - kSlack);
      ASSERT_LE(p, g.upper(j) + kSlack);
    }
    for (uint32_t j = 0; j < n; ++j) {
      // An edge maps to the cell above it or, by rounding, the one below.
      uint32_t k = g.CellOf(g.lower(j));
      EXPECT_TRUE(k == j || k + 1 == j) << "edge " << j << " -> " << k;
    }
  }
}

}  // namespace
}  // namespace ctab
