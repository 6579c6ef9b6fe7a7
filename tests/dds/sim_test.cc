// The simulated cell (runtime/sim) on a real table of the default cell,
// built here by the sampler: robots do their work, never actually collide
// (exact model), and without the table they would.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "builder/config/cell_config.h"
#include "runtime/sim/answer_audit.h"
#include "runtime/sim/cell_sim.h"
#include "runtime/sim/query_backend.h"
#include "ctab/ctab.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/server.h"
#include "tests/dds/sim_cell_table.h"
#include "tests/dds/test_tables.h"

namespace ctab::sim {
namespace {

namespace fs = std::filesystem;

class SimTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The shipped 16^3 grid (a few seconds to build). A coarser grid (8^3)
    // leaves no home of the right robot clear of the left robot's work
    // area, and the run reports home conflicts and starves (this test
    // caught that).
    BuildSimCellTable("two_delta.yaml", false, "ctab_sim_test_", &config_, &path_);
  }
  static void TearDownTestSuite() { RemoveSimCellTable(&config_, &path_); }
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

// The table's answers, except in every 20th cycle, where every question
// goes unanswered (CTAB_DDS_UNKNOWN), as over DDS when deadlines are missed.
class EveryTwentiethCycleUnanswered : public QueryBackend {
 public:
  explicit EveryTwentiethCycleUnanswered(QueryBackend* inner) : inner_(inner) {}
  void BeginCycle() override { ++cycle_; }
  void Run(MotionQuery* q, int n) override {
    if (cycle_ % 20 != 0) return inner_->Run(q, n);
    for (int i = 0; i < n; ++i) q[i].status = CTAB_DDS_UNKNOWN;
  }
  std::string Describe() const override { return "flaky"; }

 private:
  QueryBackend* inner_;
  uint64_t cycle_ = 0;
};

TEST_F(SimTest, UnansweredQuestionsPauseTheRobotsWithoutGivingUpTheirItems) {
  ASSERT_TRUE(config_ && path_);
  auto local = MakeLocalBackend(*path_, 2);
  ASSERT_TRUE(local.ok());
  SimOptions o;
  o.seconds = 30;
  const SimReport plain = RunCellSim(*config_, local->get(), o);
  auto inner = MakeLocalBackend(*path_, 2);
  ASSERT_TRUE(inner.ok());
  EveryTwentiethCycleUnanswered flaky(inner->get());
  const SimReport r = RunCellSim(*config_, &flaky, o);
  EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
  EXPECT_EQ(r.home_conflicts, 0);
  ASSERT_EQ(r.robots.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(r.robots[k].name);
    // Paused 1 cycle in 20: about 5 % slower, no items given up for it (a
    // retreat on every unanswered cycle lost most of them).
    EXPECT_GT(r.robots[k].unanswered_holds, 0u);
    EXPECT_LE(r.robots[k].missed, plain.robots[k].missed + 2);
    EXPECT_GE(r.robots[k].picks, plain.robots[k].picks * 8 / 10);
  }
}

// The table's answers, but in every 10th cycle the service is lost for a
// short spell inside the cycle: after the first question (the rest of the
// cycle's questions answer unknown) and back before the cycle ends, as a
// client is when its third missed deadline in a row is followed by a late
// reply within the same cycle. The service is never lost when a cycle
// begins.
class LostWithinCycles : public QueryBackend {
 public:
  explicit LostWithinCycles(QueryBackend* inner) : inner_(inner) {}
  void BeginCycle() override {
    ++cycle_;
    in_cycle_ = 0;
  }
  void Run(MotionQuery* q, int n) override {
    if (cycle_ % 10 != 0) return inner_->Run(q, n);
    for (int i = 0; i < n; ++i) {
      if (in_cycle_++ == 0) {
        inner_->Run(&q[i], 1);
        lost_ = true;  // a spell begins
        ++lost_events_;
        continue;
      }
      q[i].status = CTAB_DDS_UNKNOWN;
    }
    if (lost_) {
      lost_ = false;  // and ends before the cycle does
      seconds_lost_ += 1e-4;
    }
  }
  std::string Describe() const override { return "lost within cycles"; }
  uint64_t lost_events() const override { return lost_events_; }
  double seconds_lost() const override { return seconds_lost_; }
  bool service_lost() const override { return lost_; }

 private:
  QueryBackend* inner_;
  uint64_t cycle_ = 0, lost_events_ = 0;
  int in_cycle_ = 0;
  bool lost_ = false;
  double seconds_lost_ = 0;
};

TEST_F(SimTest, CyclesInTheSafeStateCountSpellsWithinACycle) {
  ASSERT_TRUE(config_ && path_);
  auto local = MakeLocalBackend(*path_, 2);
  ASSERT_TRUE(local.ok());
  LostWithinCycles flapping(local->get());
  SimOptions o;
  o.seconds = 3;
  const SimReport r = RunCellSim(*config_, &flapping, o);
  EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
  // Time lost, so cycles in the safe state: one in ten (counting only the
  // cycles that began lost read 0 here).
  EXPECT_GT(flapping.seconds_lost(), 0);
  EXPECT_EQ(r.safe_state_cycles, r.cycles / 10);
  // The audit (ctab-sim --audit) passes the safe state through.
  auto audit = AnswerAudit::Create(&flapping, {*path_});
  ASSERT_TRUE(audit.ok()) << audit.status().ToString();
  EXPECT_EQ((*audit)->lost_events(), flapping.lost_events());
  EXPECT_EQ((*audit)->seconds_lost(), flapping.seconds_lost());
  auto local2 = MakeLocalBackend(*path_, 2);
  ASSERT_TRUE(local2.ok());
  LostWithinCycles flapping2(local2->get());
  auto audit2 = AnswerAudit::Create(&flapping2, {*path_});
  ASSERT_TRUE(audit2.ok()) << audit2.status().ToString();
  const SimReport ra = RunCellSim(*config_, audit2->get(), o);
  EXPECT_EQ(ra.safe_state_cycles, ra.cycles / 10);
}

// A server killed at the sim's cycle kKill (counted after the setup's
// own BeginCycle calls, setup_cycles of them), as the client sees it: each
// cycle's
// first question waits its deadline in vain (a missed deadline), the rest
// get no time left (unknown, no miss); the third miss in a row makes the
// service lost, and from then on questions answer unknown at once.
// Before kKill, answers come in time, except that every 50th cycle has one
// miss (a slow reply), which the next answered cycle forgives.
class KilledAtCycle : public QueryBackend {
 public:
  static constexpr uint64_t kKill = 400;
  KilledAtCycle(QueryBackend* inner, int misses_to_lost, uint64_t setup_cycles)
      : inner_(inner), misses_to_lost_(misses_to_lost), setup_cycles_(setup_cycles) {}
  void BeginCycle() override {
    ++cycle_;
    first_ = true;
  }
  void Run(MotionQuery* q, int n) override {
    const uint64_t c = cycle_ > setup_cycles_ ? cycle_ - setup_cycles_ : 0;
    const bool dead = c > kKill;
    const bool slow = !dead && c > 0 && c % 50 == 0;
    if (!dead && !slow) {
      in_row_ = 0;
      return inner_->Run(q, n);
    }
    for (int i = 0; i < n; ++i) {
      q[i].status = CTAB_DDS_UNKNOWN;
      if (lost_ || !first_) continue;
      first_ = false;
      ++misses_;
      if (++in_row_ >= misses_to_lost_) {
        lost_ = true;
        ++lost_events_;
        lost_at_ = cycle_;
      }
    }
  }
  std::string Describe() const override { return "killed"; }
  uint64_t cycles() const { return cycle_; }  // BeginCycle calls, setup's too
  uint64_t lost_at() const { return lost_at_; }
  uint64_t deadline_misses() const override { return misses_; }
  uint64_t lost_events() const override { return lost_events_; }
  bool service_lost() const override { return lost_; }

 private:
  QueryBackend* inner_;
  int misses_to_lost_;
  uint64_t setup_cycles_;
  uint64_t cycle_ = 0, misses_ = 0, lost_events_ = 0, lost_at_ = 0;
  int in_row_ = 0;
  bool first_ = true, lost_ = false;
};

// The BeginCycle calls of the sim's setup (its startup checks), before its
// first cycle.
class CycleCounter : public QueryBackend {
 public:
  explicit CycleCounter(QueryBackend* inner) : inner_(inner) {}
  void BeginCycle() override { ++cycles_; }
  void Run(MotionQuery* q, int n) override { inner_->Run(q, n); }
  std::string Describe() const override { return "counter"; }
  uint64_t cycles() const { return cycles_; }

 private:
  QueryBackend* inner_;
  uint64_t cycles_ = 0;
};

uint64_t SetupCycles(const CellConfig& config, const std::string& table) {
  auto local = MakeLocalBackend(table, 2);
  if (!local.ok()) return 0;
  CycleCounter counter(local->get());
  SimOptions o;
  o.seconds = 0;
  RunCellSim(config, &counter, o);
  return counter.cycles();
}

TEST_F(SimTest, ReportsHowManyCyclesALostServerTookToBeReported) {
  ASSERT_TRUE(config_ && path_);
  const uint64_t setup = SetupCycles(*config_, *path_);
  for (int misses : {3, 5}) {
    SCOPED_TRACE(misses);
    auto local = MakeLocalBackend(*path_, 2);
    ASSERT_TRUE(local.ok());
    KilledAtCycle killed(local->get(), misses, setup);
    SimOptions o;
    o.seconds = 0.6;
    const SimReport r = RunCellSim(*config_, &killed, o);
    EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
    // One miss per cycle: lost in the cycle of the last miss, counted from
    // the first; the slow replies before never made it lost.
    EXPECT_EQ(r.timing.detections, 1u);
    EXPECT_EQ(r.timing.detect_cycles_max, static_cast<uint64_t>(misses));
    // The safe state: from the cycle it was reported in to the end.
    EXPECT_EQ(r.safe_state_cycles, killed.cycles() - killed.lost_at() + 1);
    EXPECT_GT(r.safe_state_cycles, 100u);
    // Not paced: no periods recorded.
    EXPECT_EQ(r.timing.all.count(), 0u);
  }
}

TEST_F(SimTest, PacedRunRecordsEveryCyclePeriod) {
  ASSERT_TRUE(config_ && path_);
  auto local = MakeLocalBackend(*path_, 2);
  ASSERT_TRUE(local.ok());
  KilledAtCycle killed(local->get(), 3, SetupCycles(*config_, *path_));
  SimOptions o;
  o.seconds = 0.5;
  o.realtime = true;
  const SimReport r = RunCellSim(*config_, &killed, o);
  // A period per cycle after the first; the safe state's are those that
  // follow a cycle in it (the last cycle's period is never closed).
  EXPECT_EQ(r.timing.all.count(), r.cycles - 1);
  EXPECT_EQ(r.timing.safe.count(), r.safe_state_cycles - 1);
  EXPECT_GE(r.timing.all.max_ns(), r.timing.safe.max_ns());
  EXPECT_LE(r.timing.all.Over(1100000), r.timing.all.count());
}

TEST(PeriodHistogram, QuantilesAndCountsOverALimit) {
  PeriodHistogram h;
  EXPECT_EQ(h.QuantileUs(0.5), 0);
  for (int i = 0; i < 98; ++i) h.Add(1000000);  // 1 ms
  h.Add(1100000);                               // exactly the limit: not over
  h.Add(250000000);                             // beyond the last bin
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.QuantileUs(0.5), 1000);
  EXPECT_EQ(h.QuantileUs(1.0), PeriodHistogram::kMaxBinUs);
  EXPECT_EQ(h.Over(1100000), 1u);
  EXPECT_EQ(h.Over(999000), 2u + 98u);
  EXPECT_EQ(h.max_ns(), 250000000);
}

// What a run over DDS that missed an answer leaves to go on: the first
// query without one, whether its reply came later, and the server's side.
std::string Diagnosis(QueryBackend* backend, const dds::Server* server) {
  std::string d = "first: " + backend->first_failure();
  d += "; deadline misses " + std::to_string(backend->deadline_misses());
  d += ", lost events " + std::to_string(backend->lost_events());
  if (auto n = backend->SettleReplies(std::chrono::seconds(2))) {
    d += "; replies sent " + std::to_string(n->sent) + ", on time " + std::to_string(n->on_time) +
         ", late " + std::to_string(n->late) + ", unanswered " + std::to_string(n->unanswered);
  }
  const dds::ServerCounters c = server->counters();
  d += "; server: queries " + std::to_string(c.queries) + ", refused " +
       std::to_string(c.queries_refused) + ", write failures " +
       std::to_string(c.reply_write_failures) + ", routed writers created " +
       std::to_string(c.routed_created) + " (longest " +
       std::to_string(c.routed_longest_create_ns / 1000000) + " ms), switched " +
       std::to_string(c.routed_switched);
  return d;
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
  // 10 s per cycle: never a missed deadline on a loaded test machine, so
  // decisions are exactly those of the in-process run below. (A missing
  // answer then means a lost reply, not a slow one: the failure says which.)
  DdsBackendOptions bo;
  bo.cell = config_->cell;
  bo.robots = 2;
  bo.domain = so.dds.domain;
  bo.config = so.dds.config_path;
  bo.cycle_budget = std::chrono::seconds(10);
  bo.connect_timeout = std::chrono::seconds(20);
  auto backend = MakeDdsBackend(bo);
  ASSERT_TRUE(backend.ok()) << backend.status().ToString();
  SimOptions o;
  o.seconds = 3;
  SimReport r = RunCellSim(*config_, backend->get(), o);
  EXPECT_EQ(r.actual_collisions, 0u) << r.first_collision;
  EXPECT_EQ((*backend)->failures(), 0u) << Diagnosis(backend->get(), server->get());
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

TEST_F(SimTest, WithoutServerKeepsItsCycleAndHolds) {
  ASSERT_TRUE(config_);
  dds::testing::UseProcessTag();
  DdsBackendOptions bo;
  bo.cell = config_->cell;
  bo.robots = 2;
  bo.domain = 152;  // nobody serves here
  bo.config = dds::testing::LoopbackConfig();
  bo.connect_timeout = std::chrono::milliseconds(300);
  bool found = true;
  auto t0 = std::chrono::steady_clock::now();
  auto backend = MakeDdsBackend(bo, &found);
  const double connect_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(backend.ok()) << backend.status().ToString();
  EXPECT_FALSE(found);
  EXPECT_TRUE((*backend)->service_lost());
  SimOptions o;
  o.seconds = 2;
  SimReport r = RunCellSim(*config_, backend->get(), o);
  std::printf("no server: said so after %.3f s; %llu cycles in %.3f s wall (%.0f cycles/s)\n",
              connect_s, static_cast<unsigned long long>(r.cycles), r.wall_seconds,
              static_cast<double>(r.cycles) / r.wall_seconds);
  // Every simulated cycle ran, held: the robots never move, nothing collides.
  EXPECT_EQ(r.cycles, 2000u);
  EXPECT_EQ(r.safe_state_cycles, r.cycles);
  EXPECT_EQ(r.actual_collisions, 0u);
  for (const RobotStats& s : r.robots) {
    EXPECT_EQ(s.hold_cycles, r.cycles);
    EXPECT_EQ(s.picks, 0);
  }
  EXPECT_EQ((*backend)->deadline_misses(), 0u);  // lost from the start: no query waited
  EXPECT_GT((*backend)->failures(), 0u);
  // Generous bound (a wait per query would take 2000 cycles x 0.5 ms at least).
  EXPECT_LT(r.wall_seconds, 30.0);
}

TEST_F(SimTest, TableOfAnotherModelRefused) {
  ASSERT_TRUE(config_ && path_);
  EXPECT_TRUE(CheckTableMatchesConfig(*path_, *config_).ok());
  const fs::path dir = fs::temp_directory_path();
  auto check = [&](const dds::testing::TestTableSpec& spec) {
    const std::string p = (dir / ("ctab_sim_model_" + std::to_string(::getpid()) + ".ctab")).string();
    std::ofstream(p, std::ios::binary) << dds::testing::MakeTable(spec);
    Status s = CheckTableMatchesConfig(p, *config_);
    fs::remove(p);
    return s;
  };
  std::vector<std::string> names;
  for (const auto& rb : config_->robots) names.push_back(rb.name);
  ASSERT_EQ(config_->grid[0], 16u);
  dds::testing::TestTableSpec same{.cell = config_->cell, .robots = names, .grid_cells = 16,
                                   .config_hash = ConfigHash(*config_)};
  EXPECT_TRUE(check(same).ok());
  // Another grid, everything else the config's.
  auto grid = same;
  grid.grid_cells = 8;
  Status s = check(grid);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("grid 8x8x8 (config: 16x16x16)"), std::string::npos) << s.ToString();
  // Another config hash only (another geometry, say).
  auto hash = same;
  hash.config_hash ^= 1;
  s = check(hash);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("config hash"), std::string::npos) << s.ToString();
  // Other robot names.
  auto robots = same;
  robots.robots = {"a", "b"};
  s = check(robots);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("robots a,b"), std::string::npos) << s.ToString();
}

// Runs a command line, returns its exit status and (in *out) its stdout
// and stderr.
int RunCommand(const std::string& cmd, std::string* out) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST_F(SimTest, CtabSimRefusesTableOfAnotherModelAndRunsHeldWithoutServer) {
  ASSERT_TRUE(config_ && path_);
  dds::testing::UseProcessTag();
  const std::string sim = std::string(CTAB_BINARY_DIR) + "/runtime/sim/ctab-sim";
  const std::string cfg = std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml";
  const std::string other =
      (fs::temp_directory_path() / ("ctab_sim_other_" + std::to_string(::getpid()) + ".ctab")).string();
  std::ofstream(other, std::ios::binary) << dds::testing::MakeTable({.cell = config_->cell});
  std::string out;
  EXPECT_EQ(RunCommand(sim + " " + cfg + " --local --seconds 1 --table " + other, &out), 2);
  EXPECT_NE(out.find("built from another model than the config"), std::string::npos) << out;
  out.clear();
  // Over DDS too (the table is the operator's statement of what is served).
  EXPECT_EQ(RunCommand(sim + " " + cfg + " --seconds 1 --domain 153 --connect-timeout 0.2 --table " +
                           other + " --config " + dds::testing::LoopbackConfig(),
                       &out),
            2);
  fs::remove(other);
  out.clear();
  EXPECT_EQ(RunCommand(sim + " " + cfg + " --local --seconds 1 --table " + *path_, &out), 0) << out;
  out.clear();
  // No server: says so, runs every cycle held, exit status 1 (unanswered).
  EXPECT_EQ(RunCommand(sim + " " + cfg + " --seconds 1 --domain 153 --connect-timeout 0.2 --config " +
                           dds::testing::LoopbackConfig(),
                       &out),
            1);
  EXPECT_NE(out.find("no server for cell 'two_delta' within 0.2 s"), std::string::npos) << out;
  EXPECT_NE(out.find("(1000 cycles,"), std::string::npos) << out;
  EXPECT_NE(out.find("1000 cycles (100.0% of the run) had the service lost"), std::string::npos)
      << out;
  EXPECT_NE(out.find("actual collisions: 0"), std::string::npos) << out;
}

}  // namespace
}  // namespace ctab::sim
