// ExactChecker::QueryPairStates (several pairs of one query: each robot's
// bodies once, all body pairs in SAT lanes) against the scalar PairState of
// each pair with a fresh BodyCache, and Check (the SAT of the body pairs
// its pre-test leaves, in lanes) against the scalar PairState of every
// pair: the same states for every query, over a million queries per
// shipped config (and one with a tool box per robot), uniform in the
// workspaces, beyond them (unreachable arms), and bisected onto the
// collision surface, with every body pair, random subsets of body pairs,
// and no body pair, for random subsets of the pairs in random order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "builder/swept/pair_plan.h"
#include "common/model/exact_check.h"
#include "model_test_util.h"

namespace ctab {
namespace {

using testing::LoadShipped;

struct Case {
  std::string config;
  bool booms;  // a tool box per robot (the shipped configs have none)
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.config << (c.booms ? "_booms" : ""); }

class QueryPairStatesTest : public ::testing::TestWithParam<Case> {};

TEST_P(QueryPairStatesTest, EveryStateIsTheScalarPairState) {
  CellConfig config = LoadShipped(GetParam().config);
  if (GetParam().booms) {
    for (RobotConfig& r : config.robots) r.tools.push_back({{0.0, 0.0, -0.05}, {0.2, 0.12, 0.05}});
  }
  const ExactChecker checker = MakeExactChecker(config);
  const int robots = checker.robot_count();
  const int pairs = static_cast<int>(checker.pairs().size());
  ASSERT_GT(pairs, 0);
  ASSERT_LE(pairs, 64);
  std::mt19937_64 rng(std::hash<std::string>{}(GetParam().config) + GetParam().booms);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto query = [&](double overshoot) {
    std::vector<double> q(3 * robots);
    for (int r = 0; r < robots; ++r) {
      for (int a = 0; a < 3; ++a) {
        const double lo = config.robots[r].workspace.min[a], hi = config.robots[r].workspace.max[a];
        const double pad = overshoot * (hi - lo);
        q[3 * r + a] = lo - pad + (hi - lo + 2 * pad) * unit(rng);
      }
    }
    return q;
  };
  auto mask_for = [&](int k) {
    const RobotPair& p = checker.pairs()[k];
    const int na = checker.body_count(p.a), nb = checker.body_count(p.b);
    const uint32_t kind = rng() % 8;
    if (kind < 3) return AllBodyPairs(na, nb);
    BodyPairMask m;
    if (kind == 3) return m;  // no body pair: state 0, nothing computed
    // A random subset (as MeetingPairs gives), some rows empty.
    for (int i = 0; i < na; ++i) {
      const unsigned row = static_cast<unsigned>(rng()) & ((1u << nb) - 1) & -(rng() % 3 != 0);
      m.rows[i] = static_cast<uint16_t>(row);
      m.need_a = static_cast<uint16_t>(m.need_a | (unsigned{row != 0} << i));
      m.need_b = static_cast<uint16_t>(m.need_b | row);
    }
    return m;
  };
  // Surface points: bisected between a query where some pair collides and
  // one where none does (the full check), so that pairs sit at contact.
  auto collides = [&](const std::vector<double>& q) {
    for (int k = 0; k < pairs; ++k) {
      if (checker.PairState(k, q.data()) == 1) return true;
    }
    return false;
  };
  constexpr int kQueries = 1'000'000;
  uint64_t compared = 0, colliding = 0, unreachable = 0, surface = 0, queries = 0;
  uint64_t full_compared = 0, full_colliding = 0;
  std::vector<std::vector<double>> hits, misses;
  BodyCache cache;
  std::vector<int> order(pairs);
  auto compare = [&](const std::vector<double>& q) {
    // A random subset of the pairs (at least one), in random order.
    for (int k = 0; k < pairs; ++k) order[k] = k;
    std::shuffle(order.begin(), order.end(), rng);
    const int n = 1 + static_cast<int>(rng() % pairs);
    BodyPairMask masks[64];
    for (int i = 0; i < n; ++i) masks[i] = mask_for(order[i]);
    int states[64];
    checker.QueryPairStates(q.data(), order.data(), masks, n, states);
    for (int i = 0; i < n; ++i) {
      cache.Reset();
      const int want = checker.PairState(order[i], q.data(), masks[i], &cache);
      ASSERT_EQ(states[i], want) << GetParam().config << " query " << queries << " pair "
                                 << order[i] << " (" << i << " of " << n << ")";
      colliding += want == 1;
      unreachable += want == -1;
      ++compared;
    }
    // Check (its SAT in lanes too) against the scalar PairState of every
    // pair.
    const ExactAnswer full = checker.Check(q.data());
    if (full.kind == AnswerKind::kFree || full.kind == AnswerKind::kCollision) {
      uint64_t want = 0;
      for (int k = 0; k < pairs; ++k) want |= uint64_t{checker.PairState(k, q.data()) == 1} << k;
      ASSERT_EQ(full.pair_mask, want) << GetParam().config << " query " << queries;
      ASSERT_EQ(full.kind == AnswerKind::kCollision, want != 0);
      full_colliding += want != 0;
      ++full_compared;
    }
    ++queries;
  };
  while (queries < kQueries) {
    const bool far = queries % 10 == 0;
    std::vector<double> q = query(far ? 0.6 : 0.0);
    ASSERT_NO_FATAL_FAILURE(compare(q));
    if (!far && queries % 4 == 0) (collides(q) ? hits : misses).push_back(std::move(q));
    if (hits.size() > surface && misses.size() > surface && surface < kQueries / 32) {
      std::vector<double> lo = misses[surface], hi = hits[surface], mid(lo.size());
      for (int step = 0; step < 48; ++step) {
        for (size_t j = 0; j < mid.size(); ++j) mid[j] = 0.5 * (lo[j] + hi[j]);
        (collides(mid) ? hi : lo) = mid;
      }
      // Each side several times, with other pairs and masks.
      for (int rep = 0; rep < 4; ++rep) {
        ASSERT_NO_FATAL_FAILURE(compare(lo));
        ASSERT_NO_FATAL_FAILURE(compare(hi));
      }
      ++surface;
    }
  }
  std::printf("%s%s: %llu queries, %llu states compared, %llu colliding, %llu unreachable, "
              "%llu surface pairs; %llu full checks, %llu colliding\n",
              GetParam().config.c_str(), GetParam().booms ? " with booms" : "",
              static_cast<unsigned long long>(queries),
              static_cast<unsigned long long>(compared),
              static_cast<unsigned long long>(colliding),
              static_cast<unsigned long long>(unreachable),
              static_cast<unsigned long long>(surface),
              static_cast<unsigned long long>(full_compared),
              static_cast<unsigned long long>(full_colliding));
  // The draws reach every state, so a wrong one would show.
  EXPECT_GT(colliding, compared / 100);
  EXPECT_GT(unreachable, compared / 200);
  EXPECT_GT(surface, 1000u);
  EXPECT_GT(full_colliding, full_compared / 100);
  EXPECT_LT(full_colliding, full_compared);
}

INSTANTIATE_TEST_SUITE_P(Shipped, QueryPairStatesTest,
                         ::testing::Values(Case{"two_delta", false}, Case{"two_delta_fine", false},
                                           Case{"two_delta", true},
                                           Case{"three_delta_line", false},
                                           Case{"four_delta_conveyor", false}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return i.param.config + (i.param.booms ? "_booms" : "");
                         });

}  // namespace
}  // namespace ctab
