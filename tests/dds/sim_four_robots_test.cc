// The simulated cell of four robots, two on each side of a conveyor
// (configs/four_delta_conveyor.yaml), on its three-valued table built here:
// the robots make picks (no deadlock), never actually collide (exact
// model), every lower robot's home is clear of the higher robots' work
// (the deadlock argument of runtime/sim/cell_layout.cc), and without the
// table they would collide.
#include <gtest/gtest.h>

#include <algorithm>

#include "runtime/sim/cell_sim.h"
#include "runtime/sim/query_backend.h"
#include "tests/dds/sim_cell_table.h"

namespace ctab::sim {
namespace {

class FourRobotSimTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    BuildSimCellTable("four_delta_conveyor.yaml", true, "ctab_sim_four_", &config_, &path_);
  }
  static void TearDownTestSuite() { RemoveSimCellTable(&config_, &path_); }
  // One in-process run on the suite's table; checks what every run must
  // hold (no actual collision, no home conflict, four robots' stats).
  static SimReport RunChecked(uint64_t seed, double seconds) {
    auto backend = MakeLocalBackend(*path_, 4);
    EXPECT_TRUE(backend.ok()) << backend.status().ToString();
    if (!backend.ok()) return {};
    SimOptions o;
    o.seconds = seconds;
    o.seed = seed;
    SimReport r = RunCellSim(*config_, backend->get(), o);
    EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
    EXPECT_EQ(r.home_conflicts, 0);
    EXPECT_EQ(r.robots.size(), 4u);
    return r;
  }
  static CellConfig* config_;
  static std::string* path_;
};
CellConfig* FourRobotSimTest::config_ = nullptr;
std::string* FourRobotSimTest::path_ = nullptr;

TEST_F(FourRobotSimTest, PicksWithoutCollision) {
  ASSERT_TRUE(config_ && path_);
  for (uint64_t seed : {1, 2}) {
    SCOPED_TRACE(seed);
    const SimReport r = RunChecked(seed, 20);
    EXPECT_EQ(r.cycles, 20000u);
    int picks = 0;
    for (const RobotStats& s : r.robots) picks += s.picks;
    // Before the pick ranges were fitted to the homes: 0 picks (the
    // highest robot held all the time for lower robots at home).
    EXPECT_GE(picks, 20);
    EXPECT_GT(r.predicted_collisions, 0u);  // the robots did meet
  }
}

// Every robot gets a fair share of the picks: with the strict config order
// the two robots across the belt (lowest in priority) made about one pick
// a minute each while the near ones picked; now a robot gone
// starvation_seconds without a pick decides first until it picks
// (runtime/sim/priority_order.cc). Simulated time, deterministic per seed.
TEST_F(FourRobotSimTest, EveryRobotGetsAFairShareOfThePicks) {
  ASSERT_TRUE(config_ && path_);
  for (uint64_t seed : {1, 2}) {
    SCOPED_TRACE(seed);
    const SimReport r = RunChecked(seed, 30);
    ASSERT_EQ(r.robots.size(), 4u);
    int picks = 0, fewest = 1 << 30;
    for (const RobotStats& s : r.robots) {
      picks += s.picks;
      fewest = std::min(fewest, s.picks);
      // At least 16 a minute each (the old order: 0-3 for the far side).
      EXPECT_GE(s.picks, 8) << s.name;
    }
    // No robot below half of an equal share.
    EXPECT_GE(4 * fewest * 2, picks);
  }
}

TEST_F(FourRobotSimTest, WithoutTheTableTheRobotsCollide) {
  ASSERT_TRUE(config_);
  AlwaysFree free_backend;
  SimOptions o;
  o.seconds = 20;
  SimReport r = RunCellSim(*config_, &free_backend, o);
  EXPECT_GT(r.actual_collisions, 0u);
}

}  // namespace
}  // namespace ctab::sim
