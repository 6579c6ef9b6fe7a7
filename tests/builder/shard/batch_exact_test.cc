// ctab_query_batch on three-valued tables against ctab_query one query at
// a time (its reference) and the exact model: the same answer and pair
// mask for every query, over a million draws per table (uniform in the
// workspaces and a little beyond, and pairs bisected onto the collision
// surface), in batches of random length so that the boundary queries fall
// into groups of every size. The batch settles a two-robot table's
// boundary queries in groups whose arms the exact model computes side by
// side (Table::ResolveBoundaryBatch); other tables take Query per query.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "builder/swept/pair_plan.h"
#include "common/format/table_writer.h"
#include "common/model/exact_check.h"
#include "ctab/ctab.h"
#include "runtime/src/table.h"
#include "tests/builder/build_test_util.h"
#include "tests/builder/shard/three_valued_table.h"

namespace ctab {
namespace {

struct Case {
  std::string name;
  std::string config;
  uint32_t grid;  // cells per axis (two_delta's 16 and two_delta_fine's 32 as shipped)
  bool booms;     // a tool box per robot (the shipped configs have none)
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class BatchExactness : public ::testing::TestWithParam<Case> {};

TEST_P(BatchExactness, EveryBatchAnswerIsTheSingleQueryAnswer) {
  const Case& c = GetParam();
  CellConfig config = testing::LoadConfig(c.config, {c.grid, c.grid, c.grid});
  if (c.booms) {
    for (RobotConfig& r : config.robots) r.tools.push_back({{0.0, 0.0, -0.05}, {0.2, 0.12, 0.05}});
  }
  BuildOptions options;
  options.table.layout = Layout::k4D;
  options.threads = 2;
  TableContent content;
  std::unique_ptr<rt::Table> table;
  ASSERT_NO_FATAL_FAILURE(testing::OpenThreeValued(config, options, &content, &table));
  const ExactChecker exact = MakeExactChecker(config);
  const int robots = static_cast<int>(config.robots.size());
  const size_t stride = 3 * robots;

  std::mt19937_64 rng(std::hash<std::string>{}(c.name));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr size_t kDraws = 1'000'000;
  std::vector<double> q;
  q.reserve(kDraws * stride);
  std::vector<size_t> hits, misses;
  size_t surface = 0;
  while (q.size() < kDraws * stride) {
    const size_t at = q.size() / stride;
    const double overshoot = at % 20 == 0 ? 0.02 : 0.0;  // some outside
    for (int r = 0; r < robots; ++r) {
      for (int a = 0; a < 3; ++a) {
        const double lo = config.robots[r].workspace.min[a], hi = config.robots[r].workspace.max[a];
        q.push_back(lo - overshoot + (hi - lo + 2 * overshoot) * unit(rng));
      }
    }
    if (at % 16 == 0) {
      const AnswerKind kind = exact.Check(&q[at * stride]).kind;
      if (kind == AnswerKind::kCollision) hits.push_back(at);
      if (kind == AnswerKind::kFree) misses.push_back(at);
    }
    if (hits.size() > surface && misses.size() > surface && q.size() < (kDraws - 2) * stride) {
      // Both sides of the collision surface, bisected from a colliding
      // and a free draw.
      std::vector<double> lo(&q[misses[surface] * stride], &q[misses[surface] * stride] + stride);
      std::vector<double> hi(&q[hits[surface] * stride], &q[hits[surface] * stride] + stride);
      std::vector<double> mid(stride);
      for (int step = 0; step < 48; ++step) {
        for (size_t j = 0; j < stride; ++j) mid[j] = 0.5 * (lo[j] + hi[j]);
        (exact.Check(mid.data()).kind == AnswerKind::kCollision ? hi : lo) = mid;
      }
      q.insert(q.end(), lo.begin(), lo.end());
      q.insert(q.end(), hi.begin(), hi.end());
      ++surface;
    }
  }
  const size_t n = q.size() / stride;
  std::vector<int> results(n, -100);
  std::vector<uint64_t> masks(n, ~uint64_t{0});
  for (size_t b = 0; b < n;) {
    const size_t len = std::min<size_t>(n - b, 1 + rng() % 4096);
    ASSERT_EQ(table->QueryBatch(len, &q[b * stride], &results[b], &masks[b]), 0);
    b += len;
  }
  size_t free = 0, collision = 0, mismatches = 0;
  for (size_t i = 0; i < n; ++i) {
    uint64_t mask = ~uint64_t{0};
    const int want = table->Query(&q[i * stride], &mask);
    if ((results[i] != want || masks[i] != mask) && ++mismatches <= 5) {
      ADD_FAILURE() << "query " << i << ": batch " << results[i] << " mask " << masks[i]
                    << ", single " << want << " mask " << mask;
    }
    free += want == CTAB_FREE;
    collision += want == CTAB_COLLISION;
  }
  EXPECT_EQ(mismatches, 0u);
  // And the exact model itself, on every 8th query and every surface pair.
  size_t vs_exact = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i % 8 != 0 && i < n - 2 * surface) continue;
    const AnswerKind kind = exact.Check(&q[i * stride]).kind;
    const int want = kind == AnswerKind::kFree        ? CTAB_FREE
                     : kind == AnswerKind::kCollision ? CTAB_COLLISION
                     : kind == AnswerKind::kOutside   ? CTAB_E_OUTSIDE
                                                      : CTAB_E_INVALID;
    ASSERT_EQ(results[i], want) << "query " << i;
    ++vs_exact;
  }
  std::printf("%s: %zu queries (%zu free, %zu collision, %zu surface pairs), %zu against the exact model\n",
              c.name.c_str(), n, free, collision, surface, vs_exact);
  EXPECT_GT(collision, n / 50);
  EXPECT_GT(free, n / 50);
  EXPECT_GT(surface, 1000u);
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, BatchExactness,
    ::testing::Values(Case{"two_delta", "two_delta", 16, false},
                      Case{"two_delta_fine", "two_delta_fine", 32, false},
                      Case{"two_delta_booms", "two_delta", 8, true},
                      Case{"three_delta_line", "three_delta_line", 8, false},
                      Case{"four_delta_conveyor", "four_delta_conveyor", 8, false}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace ctab
