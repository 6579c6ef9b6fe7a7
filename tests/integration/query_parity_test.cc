// `ctab query` (from a table) and `ctab-build exact` (the exact model) speak
// the same text protocol (docs/cell-model.md Section 5): on the same input they print the
// same number of lines, byte-identical `invalid` and `outside` answers, the
// same pairs wherever the exact model collides (a table never says free
// there), and only `free` or a collision where the exact model is free.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

TEST(QueryParityTest, TableAndExactModelAnswerInTheSameTokens) {
  TempDir dir;
  const std::string config = dir.File("two.yaml");
  WriteTwoDeltaConfig(config, 8);
  const std::string table = dir.File("two.ctab");
  RunResult built = RunCtabBuild({"build", config, "-o", table, "--quiet"}, dir.path());
  ASSERT_TRUE(built.exited && built.exit_code == 0) << Describe(built);

  // Random TCPs over (and a little beyond) the workspaces, plus bad lines.
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> xy(-0.45, 0.45), z(-0.82, -0.53);
  std::ostringstream q;
  q << "# parity test\n";
  for (int i = 0; i < 3000; ++i) {
    if (i % 100 == 7) q << "1 2 x 4 5 6\n";
    if (i % 100 == 8) q << "0 0 -0.7 0 0\n";
    if (i % 100 == 9) q << "0, 0, -0.7, 0, nan, -0.7\n";
    q << xy(rng) << ' ' << xy(rng) << ' ' << z(rng) << ", " << xy(rng) << ' ' << xy(rng) << ' '
      << z(rng) << '\n';
  }
  const std::string queries = dir.File("q.txt");
  WriteFileOrDie(queries, q.str());

  RunResult exact = RunCtabBuild({"exact", config, "--input", queries}, dir.path());
  ASSERT_TRUE(exact.exited && exact.exit_code == 0) << Describe(exact);
  RunResult tab = RunProcess({std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab", "query", table,
                              "--input", queries},
                             dir.path());
  ASSERT_TRUE(tab.exited && tab.exit_code == 0) << Describe(tab);

  const std::vector<std::string> e = Lines(exact.out), t = Lines(tab.out);
  ASSERT_EQ(e.size(), t.size());
  ASSERT_EQ(e.size(), 3000u + 90u);
  int invalid = 0, outside = 0, collision = 0, free_both = 0, false_alarm = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    if (StartsWith(e[i], "invalid") || StartsWith(e[i], "outside")) {
      EXPECT_EQ(t[i], e[i]) << "line " << i;
      (StartsWith(e[i], "invalid") ? invalid : outside)++;
    } else if (StartsWith(e[i], "collision")) {
      EXPECT_EQ(t[i], e[i]) << "false negative or other pairs at line " << i;
      ++collision;
    } else {
      ASSERT_EQ(e[i], "free") << "line " << i;
      EXPECT_TRUE(t[i] == "free" || t[i] == "collision left-right") << t[i];
      (t[i] == "free" ? free_both : false_alarm)++;
    }
  }
  // Every kind of answer occurred, so the comparisons above were exercised.
  EXPECT_EQ(invalid, 90);
  EXPECT_GT(outside, 100);
  EXPECT_GT(collision, 50);
  EXPECT_GT(free_both, 50);
  std::printf("parity: %d invalid, %d outside, %d collision, %d free, %d false alarms\n", invalid,
              outside, collision, free_both, false_alarm);
}

}  // namespace
}  // namespace ctab::testing
