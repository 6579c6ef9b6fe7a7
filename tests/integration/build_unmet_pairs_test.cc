// A cell whose robots can never meet (the right robot's base 5 m away):
// with `pairs: auto` there is no pair to store, and `ctab-build build`
// says so (exit 2, the reason, no table) instead of failing in the table
// writer ("pair count must be 1..64"); with the pair listed explicitly it
// writes a table whose pair has no colliding cell, in every layout, and
// that table opens and answers free inside the workspaces (the runtime
// refused such 6D and 5D tables until 2026-12-15: their empty sections sit
// at content_end).
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "ctab/ctab.h"
#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

// configs/two_delta.yaml at 8 cells per axis, the right robot moved to x =
// 5 m; pairs as given (the YAML value of `pairs:`).
std::string WriteFarApartConfig(const TempDir& dir, const std::string& pairs) {
  const std::string path = dir.File("far.yaml");
  WriteTwoDeltaConfig(path, 8);
  std::string text = ReadFileOrDie(path);
  const std::regex right_base(R"(position: \[0\.70, 0\.0, 0\.0\])");
  if (!std::regex_search(text, right_base)) ADD_FAILURE() << "two_delta.yaml: no right base line";
  text = std::regex_replace(text, right_base, "position: [5.0, 0.0, 0.0]");
  const std::regex pairs_line(R"(^pairs:.*$)", std::regex::multiline);
  if (!std::regex_search(text, pairs_line)) ADD_FAILURE() << "two_delta.yaml: no pairs line";
  text = std::regex_replace(text, pairs_line, "pairs: " + pairs);
  WriteFileOrDie(path, text);
  return path;
}

TEST(BuildUnmetPairs, AutoPairsFindNoneAndTheBuildSaysWhy) {
  TempDir dir;
  const std::string config = WriteFarApartConfig(dir, "auto");
  const std::string table = dir.path() + "/t.ctab";
  const RunResult r = RunCtabBuild({"build", config, "-o", table, "--quiet"}, dir.path());
  EXPECT_TRUE(r.exited && r.exit_code == 2) << Describe(r);
  EXPECT_NE(r.err.find("no two robots can ever collide"), std::string::npos) << Describe(r);
  EXPECT_FALSE(FileExists(table));
}

TEST(BuildUnmetPairs, ListedPairGivesATableThatAnswersFree) {
  TempDir dir;
  const std::string config = WriteFarApartConfig(dir, "[[left, right]]");
  for (const char* layout : {"6d", "5d", "4d"}) {
    SCOPED_TRACE(layout);
    const std::string table = dir.path() + "/t_" + layout + ".ctab";
    const RunResult r =
        RunCtabBuild({"build", config, "-o", table, "--layout", layout, "--quiet"}, dir.path());
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    ctab_table* t = nullptr;
    ASSERT_EQ(ctab_open(table.c_str(), &t), 0) << ctab_last_error_detail();
    double lo[3], hi[3], lo2[3], hi2[3];
    ASSERT_EQ(ctab_robot_workspace(t, 0, lo, hi), 0);
    ASSERT_EQ(ctab_robot_workspace(t, 1, lo2, hi2), 0);
    int free_answers = 0;
    for (int i = 0; i <= 10; ++i) {
      const double u = i / 10.0;
      double tcp[6];
      for (int a = 0; a < 3; ++a) {
        tcp[a] = lo[a] + u * (hi[a] - lo[a]);
        tcp[3 + a] = hi2[a] - u * (hi2[a] - lo2[a]);
      }
      uint64_t pairs = 1;
      free_answers += ctab_query(t, tcp, &pairs) == CTAB_FREE && pairs == 0;
    }
    EXPECT_EQ(free_answers, 11);
    double beyond[6] = {lo[0], lo[1], lo[2], hi2[0] + 1, lo2[1], lo2[2]};
    EXPECT_EQ(ctab_query(t, beyond, nullptr), CTAB_E_OUTSIDE);
    ctab_close(t);
  }
}

}  // namespace
}  // namespace ctab::testing
