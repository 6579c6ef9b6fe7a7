// CheckVersion: every way a received table version can be bad is rejected
// with a reason naming it, and a good one is accepted (table-driven).
#include "runtime/dds/version_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

using testing::MakeTable;
using testing::TestTableSpec;

std::unique_ptr<LoadedTable> Open(const std::string& bytes, uint64_t version) {
  ctab_table* t = nullptr;
  EXPECT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &t), 0);
  return MakeLoadedTable(t, version, bytes.size());
}

uint64_t HashOf(const std::string& bytes) { return Open(bytes, 0)->content_hash; }

struct Case {
  const char* name;
  std::string bytes;
  std::string key_cell;
  uint64_t version;
  bool announce_right_hash;
  Verdict expected;
  const char* reason_contains;
};

TEST(VersionCheckTest, TableDriven) {
  const std::string live_bytes = MakeTable({.cell = "c1", .variant = 0});
  const std::string next_bytes = MakeTable({.cell = "c1", .variant = 1});
  std::string corrupt = next_bytes;
  corrupt[corrupt.size() / 2] ^= 0x5a;  // inside some section: checksum fails
  std::string truncated = next_bytes.substr(0, next_bytes.size() / 3);
  const std::string other_cell = MakeTable({.cell = "c2", .variant = 1});
  const std::string other_robots =
      MakeTable({.cell = "c1", .robots = {"left", "middle"}, .variant = 1});
  const std::string three_robots =
      MakeTable({.cell = "c1", .robots = {"left", "right", "third"}, .variant = 1});
  auto live = Open(live_bytes, 10);

  const Case cases[] = {
      {"accept_newer", next_bytes, "c1", 11, true, Verdict::kAccept, ""},
      {"same_version_same_hash", live_bytes, "c1", 10, true, Verdict::kAlreadyLive, "already"},
      {"same_version_other_content", next_bytes, "c1", 10, true, Verdict::kReject, "not newer"},
      {"older_version", next_bytes, "c1", 9, true, Verdict::kReject, "not newer"},
      {"corrupt_bytes", corrupt, "c1", 11, false, Verdict::kReject, "open failed"},
      {"truncated", truncated, "c1", 11, false, Verdict::kReject, "open failed"},
      {"empty", "", "c1", 11, false, Verdict::kReject, "empty"},
      {"wrong_announced_hash", next_bytes, "c1", 11, false, Verdict::kReject, "content hash"},
      {"table_of_other_cell", other_cell, "c1", 11, true, Verdict::kReject, "cell 'c2'"},
      {"key_of_other_cell", next_bytes, "c2", 11, true, Verdict::kReject, "for cell 'c2'"},
      {"robot_renamed", other_robots, "c1", 11, true, Verdict::kReject, "robot 1"},
      {"robot_count", three_robots, "c1", 11, true, Verdict::kReject, "robot count"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    VersionCandidate cand;
    cand.cell = c.key_cell;
    cand.version = c.version;
    cand.bytes = c.bytes.data();
    cand.size = c.bytes.size();
    cand.content_hash = c.announce_right_hash ? HashOf(c.bytes) : 0x1234;
    VersionDecision d = CheckVersion(cand, "c1", live.get());
    EXPECT_EQ(static_cast<int>(d.verdict), static_cast<int>(c.expected)) << d.reason;
    EXPECT_NE(d.reason.find(c.reason_contains), std::string::npos) << d.reason;
    EXPECT_EQ(d.table != nullptr, c.expected == Verdict::kAccept);
  }
}

TEST(VersionCheckTest, FirstTableAcceptsAnyRobots) {
  const std::string bytes = MakeTable({.cell = "c1", .robots = {"a", "b", "c"}});
  VersionCandidate cand{"c1", 1, HashOf(bytes), bytes.data(), bytes.size()};
  VersionDecision d = CheckVersion(cand, "c1", nullptr);
  ASSERT_EQ(d.verdict, Verdict::kAccept) << d.reason;
  EXPECT_EQ(d.table->robot_count(), 3);
  EXPECT_EQ(d.table->version, 1u);
}

// The cell model of the live table (or of --expect-config) pins every
// version: config hash, grid, robot names and workspaces; the limits bound
// size, version numbers and robot count. Each refusal names what differs.
TEST(VersionCheckTest, ModelAndLimits) {
  const TestTableSpec base{.cell = "c1", .variant = 0, .config_hash = 0xabc};
  const std::string live_bytes = MakeTable(base);
  auto live = Open(live_bytes, 10);
  const CellModel model = ModelOf(*live, "the first table");
  TestTableSpec s = base;
  s.variant = 1;
  const std::string next = MakeTable(s);
  s.config_hash = 0xdef;
  const std::string other_hash = MakeTable(s);
  s = base;
  s.variant = 1;
  s.grid_cells = 8;
  const std::string other_grid = MakeTable(s);
  s.grid_cells = 4;
  s.grow_x = 0.01;
  const std::string other_workspace = MakeTable(s);
  s.grow_x = 0;
  s.robots = {"right", "left"};
  const std::string swapped = MakeTable(s);
  s.robots = {"r0", "r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8"};
  const std::string nine = MakeTable(s);
  const uint64_t now_ms = 1700000000000;
  const VersionLimits limits{.max_table_bytes = std::max(other_grid.size(), nine.size()) + 64,
                             .max_version_jump = 1000};
  s = base;
  s.variant = 1;
  s.fill_codes = 4000;
  s.grid_cells = 8;  // room for 4000 codes
  const std::string big = MakeTable(s);
  ASSERT_GT(big.size(), limits.max_table_bytes);

  struct ModelCase {
    const char* name;
    const std::string* bytes;
    uint64_t version;
    const LoadedTable* live;
    Verdict expected;
    const char* reason_contains;
  } cases[] = {
      {"same_model", &next, 11, live.get(), Verdict::kAccept, ""},
      {"other_config_hash", &other_hash, 11, live.get(), Verdict::kReject, "config hash"},
      {"other_grid", &other_grid, 11, live.get(), Verdict::kReject, "grid 8x8x8 != 4x4x4"},
      {"other_workspace", &other_workspace, 11, live.get(), Verdict::kReject, "workspace"},
      {"robots_swapped", &swapped, 11, live.get(), Verdict::kReject, "robot 0 is 'right'"},
      {"nine_robots", &nine, 11, nullptr, Verdict::kReject, "9 robots"},
      {"too_big", &big, 11, live.get(), Verdict::kReject, "more than the limit"},
      {"jump_within_bound", &next, now_ms + 1000, live.get(), Verdict::kAccept, ""},
      {"jump_past_clock", &next, now_ms + 1001, live.get(), Verdict::kReject, "ahead"},
      {"max_u64", &next, ~uint64_t{0}, live.get(), Verdict::kReject, "ahead"},
      {"max_u64_no_table", &next, ~uint64_t{0}, nullptr, Verdict::kReject, "ahead"},
  };
  for (const ModelCase& c : cases) {
    SCOPED_TRACE(c.name);
    VersionCandidate cand{"c1", c.version, HashOf(*c.bytes), c.bytes->data(), c.bytes->size()};
    // nine_robots: no model (a first table) so the robot limit alone refuses it.
    const CellModel* m = c.live != nullptr ? &model : nullptr;
    VersionDecision d = CheckVersion(cand, "c1", c.live, m, limits, now_ms);
    EXPECT_EQ(static_cast<int>(d.verdict), static_cast<int>(c.expected)) << d.reason;
    EXPECT_NE(d.reason.find(c.reason_contains), std::string::npos) << d.reason;
  }
  // Ahead of a live version past the clock: the live version is the base.
  auto far_live = Open(live_bytes, now_ms + 5000);
  VersionCandidate cand{"c1", now_ms + 5900, HashOf(next), next.data(), next.size()};
  EXPECT_EQ(CheckVersion(cand, "c1", far_live.get(), &model, limits, now_ms).verdict,
            Verdict::kAccept);
  cand.version = now_ms + 6001;
  EXPECT_EQ(CheckVersion(cand, "c1", far_live.get(), &model, limits, now_ms).verdict,
            Verdict::kReject);
  // A hash-only model (--expect-config HASH) checks the hash alone.
  auto hash_only = ParseExpectedModel("0000000000000abc");
  ASSERT_TRUE(hash_only.ok()) << hash_only.status().ToString();
  EXPECT_FALSE(hash_only->full);
  EXPECT_EQ(ModelMismatch(*Open(other_grid, 1), *hash_only), "");
  EXPECT_NE(ModelMismatch(*Open(other_hash, 1), *hash_only).find("config hash"),
            std::string::npos);
}

TEST(VersionCheckTest, ExpectedModelFromHashTableOrNothingElse) {
  auto h = ParseExpectedModel("0x00000000000000FF");
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->config_hash, 0xffu);
  const std::string path = ::testing::TempDir() + "/expect_model.ctab";
  {
    std::ofstream(path, std::ios::binary) << MakeTable({.cell = "c1", .config_hash = 7});
  }
  auto t = ParseExpectedModel(path);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_TRUE(t->full);
  EXPECT_EQ(t->config_hash, 7u);
  EXPECT_EQ(t->robot_names, (std::vector<std::string>{"left", "right"}));
  const std::string yaml = ::testing::TempDir() + "/expect_model.yaml";
  { std::ofstream(yaml) << "cell: c1\n"; }
  auto y = ParseExpectedModel(yaml);
  ASSERT_FALSE(y.ok());
  EXPECT_NE(y.status().ToString().find("does not load cell YAML"), std::string::npos);
  EXPECT_FALSE(ParseExpectedModel("/nonexistent/x").ok());
  EXPECT_FALSE(ParseExpectedModel("12345").ok());
}

}  // namespace
}  // namespace ctab::dds
