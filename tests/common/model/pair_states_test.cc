// ExactChecker::PairStates (several queries of one pair, their arms side by
// side) against the one-query PairState with a fresh BodyCache, its
// reference: the same state for every query, over millions of queries of
// every pair of every shipped config, uniform in the workspaces, beyond
// them (unreachable arms), and bisected onto the collision surface, with
// every body pair, random subsets of body pairs, and no body pair, in
// groups of every size 1..kMaxPairStates.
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

struct Draw {
  std::vector<double> tcp;
  BodyPairMask mask;
};

class PairStatesTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PairStatesTest, EveryStateIsTheOneQueryState) {
  const CellConfig config = LoadShipped(GetParam());
  const ExactChecker checker = MakeExactChecker(config);
  const int robots = checker.robot_count();
  const int pairs = static_cast<int>(checker.pairs().size());
  ASSERT_GT(pairs, 0);
  std::mt19937_64 rng(std::hash<std::string>{}(GetParam()));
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
  // Per pair: uniform draws, draws beyond the workspaces (a fifth of them
  // reach beyond the arms), and surface points between colliding and free.
  constexpr int kPerPair = 1 << 18;
  uint64_t compared = 0, colliding = 0, unreachable = 0, surface = 0;
  for (int k = 0; k < pairs; ++k) {
    std::vector<Draw> draws;
    std::vector<std::vector<double>> hits, misses;
    while (static_cast<int>(draws.size()) < kPerPair) {
      const bool far = draws.size() % 10 == 0;
      std::vector<double> q = query(far ? 0.6 : 0.0);
      const int full = checker.PairState(k, q.data());
      if (!far) (full == 1 ? hits : misses).push_back(q);
      draws.push_back({std::move(q), mask_for(k)});
      if (hits.size() > surface && misses.size() > surface && surface < kPerPair / 8) {
        // Bisect between a colliding and a free query onto the surface.
        std::vector<double> lo = misses[surface], hi = hits[surface], mid(lo.size());
        for (int step = 0; step < 48; ++step) {
          for (size_t j = 0; j < mid.size(); ++j) mid[j] = 0.5 * (lo[j] + hi[j]);
          (checker.PairState(k, mid.data()) == 1 ? hi : lo) = mid;
        }
        draws.push_back({lo, mask_for(k)});
        draws.push_back({hi, mask_for(k)});
        ++surface;
      }
    }
    BodyCache cache;
    size_t i = 0;
    while (i < draws.size()) {
      const int n = std::min<int>(1 + static_cast<int>(rng() % kMaxPairStates),
                                  static_cast<int>(draws.size() - i));
      const double* tcps[kMaxPairStates];
      BodyPairMask masks[kMaxPairStates];
      for (int q = 0; q < n; ++q) {
        tcps[q] = draws[i + q].tcp.data();
        masks[q] = draws[i + q].mask;
      }
      int states[kMaxPairStates];
      checker.PairStates(k, tcps, masks, n, states);
      for (int q = 0; q < n; ++q) {
        cache.Reset();
        const int want = checker.PairState(k, tcps[q], masks[q], &cache);
        ASSERT_EQ(states[q], want) << GetParam() << " pair " << k << " draw " << i + q
                                   << " of a group of " << n;
        colliding += want == 1;
        unreachable += want == -1;
        ++compared;
      }
      i += n;
    }
  }
  std::printf("%s: %llu states compared, %llu colliding, %llu unreachable, %llu surface pairs\n",
              GetParam().c_str(), static_cast<unsigned long long>(compared),
              static_cast<unsigned long long>(colliding),
              static_cast<unsigned long long>(unreachable),
              static_cast<unsigned long long>(surface));
  // The draws reach every state, so a wrong one would show.
  EXPECT_GT(colliding, compared / 100);
  EXPECT_GT(unreachable, compared / 200);
  EXPECT_GT(surface, 1000u);
}

INSTANTIATE_TEST_SUITE_P(Shipped, PairStatesTest,
                         ::testing::Values("two_delta", "two_delta_fine", "three_delta_line",
                                           "four_delta_conveyor"));

}  // namespace
}  // namespace ctab
