// The simulated cell (runtime/sim) on a real table of the default cell,
// built here by the sampler: robots do their work, never actually collide
// (exact model), and without the table they would.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "builder/shard/build_api.h"
#include "common/format/table_writer.h"
#include "builder/config/cell_config.h"
#include "runtime/sim/cell_sim.h"
#include "runtime/sim/query_backend.h"
#include "ctab/ctab.h"
#include "runtime/dds/server.h"
#include "tests/dds/test_tables.h"

namespace ctab::sim {
namespace {

namespace fs = std::filesystem;

// Answers every query "free": the cell without collision avoidance.
class AlwaysFree : public QueryBackend {
 public:
  void Run(MotionQuery* q, int n) override {
    for (int i = 0; i < n; ++i) q[i].status = CTAB_FREE;
  }
  std::string Describe() const override { return "always free"; }
};

class SimTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto config = LoadCellConfig(std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml");
    ASSERT_TRUE(config.ok()) << config.status().ToString();
    config_ = new CellConfig(*config);
    // The shipped 16^3 grid (a few seconds to build). A coarser grid (8^3)
    // leaves no home of the right robot clear of the left robot's work
    // area, and the run reports home conflicts and starves (this test
    // caught that).
    BuildOptions o;
    o.table = config_->table;
    auto content = BuildTable(*config_, o);
    ASSERT_TRUE(content.ok()) << content.status().ToString();
    auto bytes = SerializeTable(*content);
    ASSERT_TRUE(bytes.ok());
    path_ = new std::string((fs::temp_directory_path() /
                             ("ctab_sim_test_" + std::to_string(::getpid()) + ".ctab"))
                                .string());
    std::ofstream(*path_, std::ios::binary) << *bytes;
  }
  static void TearDownTestSuite() {
    if (path_) fs::remove(*path_);
    delete path_;
    delete config_;
  }
  static CellConfig* config_;
  static std::string* path_;
};
CellConfig* SimTest::config_ = nullptr;
std::string* SimTest::path_ = nullptr;

TEST_F(SimTest, LocalRunPicksWithoutCollision) {
  ASSERT_TRUE(config_ && path_);
  for (uint64_t seed : {1, 2}) {
    SCOPED_TRACE(seed);
    auto backend = MakeLocalBackend(*path_, 2);
    ASSERT_TRUE(backend.ok()) << backend.status().ToString();
    SimOptions o;
    o.seconds = 30;
    o.seed = seed;
    SimReport r = RunCellSim(*config_, backend->get(), o);
    EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
    EXPECT_EQ(r.cycles, 30000u);
    EXPECT_EQ(r.home_conflicts, 0);
    ASSERT_EQ(r.robots.size(), 2u);
    for (const RobotStats& s : r.robots) {
      SCOPED_TRACE(s.name);
      // Both keep working (no deadlock, no starvation): at least 10 picks
      // per minute each, and neither holds for more than a fifth of the run.
      EXPECT_GE(s.picks, 5);
      EXPECT_LT(s.hold_cycles, r.cycles / 5);
    }
    EXPECT_GT(r.predicted_collisions, 0u);  // the robots did meet
  }
}

TEST_F(SimTest, WithoutTheTableTheRobotsCollide) {
  ASSERT_TRUE(config_);
  // Stress mode (every pick next to the shared zone): without the table the
  // robots collide, and the ground-truth check must see it...
  AlwaysFree backend;
  SimOptions o;
  o.seconds = 30;
  o.shared_zone_picks = true;
  EXPECT_GT(RunCellSim(*config_, &backend, o).actual_collisions, 0u);
  // ...while with the table they never do. (The lower robot mostly starves
  // in this mode: the shared zone goes to the higher one.)
  auto local = MakeLocalBackend(*path_, 2);
  ASSERT_TRUE(local.ok());
  SimReport r = RunCellSim(*config_, local->get(), o);
  EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
  EXPECT_GT(r.predicted_collisions, 1000u);
  // No deadlock: the highest-priority robot keeps working (it got stuck
  // behind the lower one before escape steps existed).
  EXPECT_GE(r.robots[0].picks, 10);
}

TEST_F(SimTest, OverDdsAgainstServer) {
  ASSERT_TRUE(config_ && path_);
  dds::testing::UseProcessTag();
  dds::ServerOptions so;
  so.cell = config_->cell;
  so.table_path = *path_;
  so.dds.domain = 151;
  so.dds.config_path = dds::testing::LoopbackConfig();
  so.log = false;
  auto server = dds::Server::Start(so);
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  // 2 s per reply: never a timeout on a loaded test machine, so decisions
  // are exactly those of the in-process run below.
  auto backend = MakeDdsBackend(config_->cell, 2, so.dds.domain, so.dds.config_path, 2000);
  ASSERT_TRUE(backend.ok()) << backend.status().ToString();
  SimOptions o;
  o.seconds = 3;
  SimReport r = RunCellSim(*config_, backend->get(), o);
  EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
  EXPECT_EQ((*backend)->failures(), 0u);
  EXPECT_EQ(r.query_errors, 0u);
  EXPECT_GT(r.queries, 3000u);
  // The same run in process gives the same decisions (same answers).
  auto local = MakeLocalBackend(*path_, 2);
  ASSERT_TRUE(local.ok());
  SimReport l = RunCellSim(*config_, local->get(), o);
  EXPECT_EQ(l.queries, r.queries);
  EXPECT_EQ(l.predicted_collisions, r.predicted_collisions);
  for (size_t i = 0; i < l.robots.size(); ++i) {
    EXPECT_EQ(l.robots[i].picks, r.robots[i].picks);
    EXPECT_EQ(l.robots[i].hold_cycles, r.robots[i].hold_cycles);
  }
}

}  // namespace
}  // namespace ctab::sim
