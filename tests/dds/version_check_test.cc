// CheckVersion: every way a received table version can be bad is rejected
// with a reason naming it, and a good one is accepted (table-driven).
#include "runtime/dds/version_check.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace ctab::dds
