// Three-valued tables (builder/shard/three_valued.h) against the
// brute-force reference (BruteForceThreeValued: every cell, every body and
// core pair, the SAT): on small grids of cells with tools (cores exist),
// every layout, folded and not, the colliding sets are exactly the
// reference's and the not-free sets are unchanged; with clustering the
// colliding set is still the reference's (clustering only makes boundary
// cells). Then the runtime: a serialized three-valued table answers every
// query exactly as ExactChecker does (random queries, queries in boundary
// cells, and queries bisected onto the collision surface).
#include "builder/shard/three_valued.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "builder/sample/brute_force.h"
#include "builder/sample/pair_space.h"
#include "builder/sample/robot_cells.h"
#include "builder/shard/build_api.h"
#include "builder/swept/core_bodies.h"
#include "builder/swept/moving_bodies.h"
#include "builder/swept/pair_plan.h"
#include "common/format/table_writer.h"
#include "common/model/exact_check.h"
#include "ctab/ctab.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"
#include "tests/builder/build_test_util.h"
#include "tests/builder/shard/three_valued_table.h"

namespace ctab {
namespace {

struct Case {
  std::string name;
  std::string config;
  uint32_t grid;
  Layout layout;
  SymmetryMode symmetry;
  uint32_t threshold;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// A cell config with a big boom tool on every robot, pointing at the
// neighbours, so that many cells are proven colliding through tool cores.
CellConfig WithBooms(CellConfig config) {
  for (RobotConfig& r : config.robots) {
    r.tools.push_back({{0.0, 0.0, -0.05}, {0.2, 0.12, 0.05}});
  }
  return config;
}

BuildOptions OptionsOf(const Case& c) {
  BuildOptions o;
  o.table.layout = c.layout;
  o.table.symmetry = c.symmetry;
  o.table.threshold = c.threshold;
  o.threads = 2;
  return o;
}

// Every (unfolded) 6D cell's state as the table says: 0 free, 1 boundary,
// 2 colliding.
uint8_t TableState(const PairTable& not_free, const PairTable& colliding,
                   const std::array<uint32_t, 3>& grid, const std::array<uint32_t, 6>& c) {
  testing::TableDecoder nf(not_free, grid), col(colliding, grid);
  if (col.Colliding(c)) return 2;
  return nf.Colliding(c) ? 1 : 0;
}

class ThreeValuedVsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(ThreeValuedVsBruteForce, SameStatesAsTheReference) {
  const Case& c = GetParam();
  const CellConfig config = WithBooms(testing::LoadConfig(c.config, {c.grid, c.grid, c.grid}));
  Result<TableContent> built = BuildTable(config, OptionsOf(c));
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  TableContent content = std::move(built).value();
  const std::vector<PairTable> two_valued = content.pairs;
  ASSERT_TRUE(MakeThreeValued(config, 2, &content).ok());
  ASSERT_EQ(content.colliding.size(), content.pairs.size());

  std::vector<DeltaRobot> robots;
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  uint64_t colliding_total = 0, boundary_total = 0;
  for (size_t k = 0; k < content.pairs.size(); ++k) {
    const PairTable& t = content.pairs[k];
    SCOPED_TRACE("pair " + std::to_string(k));
    // The not-free set is untouched.
    EXPECT_EQ(t.codes, two_valued[k].codes);
    EXPECT_EQ(t.slice_words, two_valued[k].slice_words);
    const RobotCells a = RobotCells::Compute(robots[t.robot_a], config.grid, {}, 2);
    const RobotCells b = RobotCells::Compute(robots[t.robot_b], config.grid, {}, 2);
    auto witnesses_of = [&](const DeltaRobot& robot) {
      std::vector<CellWitnesses> out;
      for (uint32_t x = 0; x < c.grid; ++x)
        for (uint32_t y = 0; y < c.grid; ++y)
          for (uint32_t z = 0; z < c.grid; ++z) {
            const TcpBox box = GridCellBox(robot.config(), config.grid, {x, y, z});
            BodySet s;
            CoreBodies(robot, box, &s);
            MovingBodySet m;
            MovingBodies(robot, box, &m);
            out.push_back({std::vector<Obb>(s.body.begin(), s.body.begin() + s.count),
                           std::vector<MovingBox>(m.body.begin(), m.body.begin() + m.count)});
          }
      return out;
    };
    // The reference over the unfolded space: a folded table answers a
    // mirrored cell from its stored cell, which the reference's folded
    // rule (cell and mirror both proven) covers.
    const PairSpace full = MakePairSpace(t.robot_a, t.robot_b, Layout::k6D, {}, false, config.grid);
    const std::vector<uint8_t> ref =
        BruteForceThreeValued(full, a, b, witnesses_of(robots[t.robot_a]),
                              witnesses_of(robots[t.robot_b]));
    uint64_t mismatches = 0;
    for (uint64_t lin = 0; lin < ref.size(); ++lin) {
      uint32_t c6[6];
      Unlinear6(full, lin, c6);
      std::array<uint32_t, 6> cell;
      for (int j = 0; j < 6; ++j) cell[j] = c6[j];
      uint8_t want = ref[lin];
      if (t.folded && want == 2) {
        uint32_t m[6] = {c6[0], c.grid - 1 - c6[1], c6[2], c6[3], c.grid - 1 - c6[4], c6[5]};
        if (ref[Linear6(full, m)] != 2) want = 1;  // its mirror is not proven: boundary
      }
      const uint8_t got = TableState(t, content.colliding[k], config.grid, cell);
      // Clustering adds not-free cells (free -> boundary), nothing else.
      const bool ok = got == want || (c.threshold > 0 && want == 0 && got == 1);
      if (!ok && ++mismatches <= 5) {
        ADD_FAILURE() << "cell " << lin << ": table " << int(got) << ", reference " << int(want);
      }
      colliding_total += got == 2;
      boundary_total += got == 1;
    }
    EXPECT_EQ(mismatches, 0u);
  }
  EXPECT_GT(colliding_total, 0u) << "no colliding cell: the test would prove nothing";
  EXPECT_GT(boundary_total, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Small, ThreeValuedVsBruteForce,
    ::testing::Values(
        Case{"two_delta_6d", "two_delta", 8, Layout::k6D, SymmetryMode::kOff, 0},
        Case{"two_delta_5d", "two_delta", 8, Layout::k5D, SymmetryMode::kOff, 0},
        Case{"two_delta_4d", "two_delta", 8, Layout::k4D, SymmetryMode::kOff, 0},
        Case{"two_delta_4d_fold", "two_delta", 8, Layout::k4D, SymmetryMode::kAuto, 0},
        Case{"two_delta_6d_fold", "two_delta", 8, Layout::k6D, SymmetryMode::kAuto, 0},
        Case{"two_delta_4d_t5", "two_delta", 8, Layout::k4D, SymmetryMode::kAuto, 5},
        Case{"three_delta_line_5d", "three_delta_line", 8, Layout::k5D, SymmetryMode::kAuto, 0}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// The runtime on a three-valued table against the exact checker.
class RuntimeExactness : public ::testing::TestWithParam<Case> {};

TEST_P(RuntimeExactness, EveryQueryAnsweredAsTheExactModel) {
  const Case& c = GetParam();
  CellConfig config = testing::LoadConfig(c.config, {c.grid, c.grid, c.grid});
  if (c.name.find("booms") != std::string::npos) config = WithBooms(config);
  TableContent content;
  std::unique_ptr<rt::Table> table;
  ASSERT_NO_FATAL_FAILURE(testing::OpenThreeValued(config, OptionsOf(c), &content, &table));
  const ExactChecker exact = MakeExactChecker(config);
  ASSERT_EQ(exact.pairs().size(), content.pairs.size());
  const int n = static_cast<int>(config.robots.size());
  std::mt19937_64 rng(c.grid * 7 + n);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto random_query = [&](double overshoot) {
    std::vector<double> q(3 * n);
    for (int r = 0; r < n; ++r) {
      for (int a = 0; a < 3; ++a) {
        const double lo = config.robots[r].workspace.min[a], hi = config.robots[r].workspace.max[a];
        q[3 * r + a] = lo - overshoot + (hi - lo + 2 * overshoot) * unit(rng);
      }
    }
    return q;
  };
  uint64_t checked = 0, collisions = 0, boundary = 0, surface = 0;
  auto check = [&](const std::vector<double>& q) {
    const ExactAnswer want = exact.Check(q.data());
    uint64_t mask = 0;
    const int got = table->Query(q.data(), &mask);
    uint64_t portable_mask = 0;
    const int portable = table->QueryPortable(q.data(), &portable_mask);
    ++checked;
    switch (want.kind) {
      case AnswerKind::kFree: EXPECT_EQ(got, CTAB_FREE); break;
      case AnswerKind::kCollision:
        ++collisions;
        EXPECT_EQ(got, CTAB_COLLISION);
        EXPECT_EQ(mask, want.pair_mask);
        break;
      case AnswerKind::kOutside: EXPECT_EQ(got, CTAB_E_OUTSIDE); break;
      case AnswerKind::kInvalid: EXPECT_EQ(got, CTAB_E_INVALID); break;
    }
    EXPECT_EQ(portable, got);
    EXPECT_EQ(portable_mask, mask);
    return want.kind == AnswerKind::kCollision;
  };
  std::vector<std::vector<double>> hits, misses;
  for (int i = 0; i < 20000; ++i) {
    const std::vector<double> q = random_query(i % 10 == 0 ? 0.02 : 0.0);
    (check(q) ? hits : misses).push_back(q);
    // In a boundary cell (not-free, not colliding): the exact model decided.
    uint32_t cells[3 * 64];
    if (table->CellsOf(q.data(), cells) == 0) {
      const rt::PairView& p = table->view().pairs[0];
      uint32_t c6[6];
      for (int j = 0; j < 3; ++j) {
        c6[j] = cells[3 * p.robot_a + j];
        c6[3 + j] = cells[3 * p.robot_b + j];
      }
      if (rt::CellCollides(p, c6) && !rt::CellCollides(table->view().colliding[0], c6)) ++boundary;
    }
  }
  // Onto the collision surface: bisect between a colliding and a free query.
  for (size_t i = 0; i < 500 && i < hits.size() && i < misses.size(); ++i) {
    std::vector<double> lo = misses[i], hi = hits[i], mid(lo.size());
    for (int step = 0; step < 50; ++step) {
      for (size_t j = 0; j < mid.size(); ++j) mid[j] = 0.5 * (lo[j] + hi[j]);
      (exact.Check(mid.data()).kind == AnswerKind::kCollision ? hi : lo) = mid;
    }
    check(lo);
    check(hi);
    surface += 2;
  }
  EXPECT_GT(collisions, 100u);
  EXPECT_GT(boundary, 100u);
  EXPECT_GT(surface, 100u);
  // Batch and the C API give the same answers.
  std::vector<double> batch;
  for (const auto& q : hits) batch.insert(batch.end(), q.begin(), q.end());
  std::vector<int> results(hits.size());
  ASSERT_EQ(table->QueryBatch(hits.size(), batch.data(), results.data(), nullptr), 0);
  for (int r : results) EXPECT_EQ(r, CTAB_COLLISION);
}

INSTANTIATE_TEST_SUITE_P(
    Cells, RuntimeExactness,
    ::testing::Values(Case{"two_delta_4d", "two_delta", 16, Layout::k4D, SymmetryMode::kAuto, 0},
                      Case{"two_delta_5d", "two_delta", 8, Layout::k5D, SymmetryMode::kAuto, 0},
                      Case{"two_delta_6d_booms", "two_delta", 8, Layout::k6D, SymmetryMode::kOff, 0},
                      Case{"two_delta_4d_t9_booms", "two_delta", 8, Layout::k4D,
                           SymmetryMode::kAuto, 9},
                      Case{"three_delta_line_4d", "three_delta_line", 8, Layout::k4D,
                           SymmetryMode::kAuto, 0},
                      // Six pairs: the multi-pair kernel's cells go to the
                      // exact check of every boundary pair at once.
                      Case{"four_delta_conveyor_4d", "four_delta_conveyor", 8, Layout::k4D,
                           SymmetryMode::kAuto, 0},
                      Case{"four_delta_conveyor_6d", "four_delta_conveyor", 8, Layout::k6D,
                           SymmetryMode::kAuto, 0}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace ctab
