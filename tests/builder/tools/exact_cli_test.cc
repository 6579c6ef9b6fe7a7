// `ctab-build exact` end to end: the binary on every shipped config, with
// query lines on stdin and through --input, including comments, blank and
// malformed lines; bad configs and usage errors.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "common/query_text.h"
#include "tests/builder/tools/cli_run.h"
#include "tests/common/model/model_test_util.h"

namespace ctab {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::ShellQuote;

class ExactCliTest : public testing::CtabBuildCliTest {
 protected:
  // Runs `ctab-build exact ARGS` with `stdin_text` on stdin.
  CliRun Exact(const std::string& args, const std::string& stdin_text = "") {
    return testing::RunCtabBuild("exact " + args, dir_, Write("stdin.txt", stdin_text));
  }
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

struct Case {
  std::string line;
  std::string expected;  // "" = comment/blank: no answer line
};

// Two robots, the geometry of two_delta (also two_delta_fine). The
// collision puts both TCPs at world (0.35, 0, -0.7), so arm 0 of both
// shares its plate joint; the free case is far apart (exact_check_test
// proves both with independent arguments).
std::vector<Case> TwoRobotCases() {
  return {
      {"# a comment line", ""},
      {"0.35 0 -0.7 -0.35 0 -0.7", "collision left-right"},
      {"", ""},
      {"-0.4,0,-0.7, 0.4,0,-0.7", "free"},
      {"   ", ""},
      {"0.5 0 -0.7 0 0 -0.7", "outside left"},
      {"0 0.41 -0.7 0 0 -0.9", "outside left right"},
      {"1 2 3", "invalid expected 6 numbers, got 3"},
      {"nan 0 -0.7 0 0 -0.7", "invalid not finite: 'nan'"},
      {"0 0 -0.7 0 zero -0.7", "invalid not a number: 'zero'"},
      {"0,,0 -0.7 0 0 -0.7", "invalid empty field"},
      {"0.35\t0\t-0.7\t-0.35\t0\t-0.7", "collision left-right"},  // still answering after bad lines
  };
}

std::vector<Case> ThreeRobotCases() {
  return {
      {"0.35 0 -0.7 -0.35 0 -0.7 0 0 -0.7", "collision a-b"},
      {"0 0 -0.7 0.35 0 -0.7 -0.35 0 -0.7", "collision b-c"},
      {"0.35 0 -0.7 -0.35 0 -0.7 0.5 0 -0.7", "outside c"},
      {"0.35 0 -0.7 -0.35 0 -0.7", "invalid expected 9 numbers, got 6"},
      {"# c is never checked against a (pairs: auto drops it)", ""},
      {"0.35 0 -0.7 -0.35 0 -0.7 0 0 -0.7", "collision a-b"},
  };
}

void ExpectAnswers(const std::string& config_name, const std::vector<Case>& cases,
                   const CliRun& r) {
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::string> expected;
  for (const Case& c : cases) {
    if (!c.expected.empty()) expected.push_back(c.expected);
  }
  EXPECT_EQ(Lines(r.out), expected) << config_name;
  // The binary agrees with the library on every query line.
  const ExactChecker checker = MakeExactChecker(testing::LoadShipped(config_name));
  std::vector<std::string> library;
  for (const Case& c : cases) {
    const ParsedLine p = ParseQueryLine(c.line, checker.robot_count());
    if (p.kind == LineKind::kQuery)
      library.push_back(checker.Format(checker.Check(p.values.data())));
    if (p.kind == LineKind::kInvalid)
      library.push_back(FormatAnswer(AnswerKind::kInvalid, {}, p.reason));
  }
  EXPECT_EQ(Lines(r.out), library) << config_name;
}

TEST_F(ExactCliTest, AnswersEveryShippedConfigOnStdinAndFromAFile) {
  for (const std::string& name : testing::ShippedConfigNames()) {
    const std::vector<Case> cases =
        name == "three_delta_line" ? ThreeRobotCases() : TwoRobotCases();
    std::string text;
    for (const Case& c : cases) text += c.line + "\n";
    const std::string config = testing::ConfigPath(name);
    ExpectAnswers(name, cases, Exact(ShellQuote(config), text));
    const std::string file = Write("queries.txt", text);
    ExpectAnswers(name, cases, Exact(ShellQuote(config) + " --input " + ShellQuote(file)));
  }
}

TEST_F(ExactCliTest, LastLineWithoutNewlineIsAnswered) {
  const CliRun r = Exact(ShellQuote(testing::ConfigPath("two_delta")), "-0.4 0 -0.7 0.4 0 -0.7");
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "free\n");
}

TEST_F(ExactCliTest, BadConfigExitsOneWithTheLoadersError) {
  std::string text = Read(testing::ConfigPath("two_delta"));
  const size_t at = text.find("upper_arm: 0.350");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "upper_arm: -0.35");
  const std::string bad = Write("bad.yaml", text);
  const CliRun r = Exact(ShellQuote(bad), "0 0 -0.7 0 0 -0.7\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("upper_arm"), std::string::npos) << r.err;

  const CliRun missing = Exact(ShellQuote((dir_ / "nope.yaml").string()));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("nope.yaml"), std::string::npos) << missing.err;
}

TEST_F(ExactCliTest, UsageErrorsAndHelp) {
  EXPECT_EQ(Exact("").status, 2);
  EXPECT_EQ(Exact("a.yaml b.yaml").status, 2);
  EXPECT_EQ(Exact("--bogus").status, 2);
  EXPECT_EQ(Exact(ShellQuote(testing::ConfigPath("two_delta")) + " --input").status, 2);
  const CliRun help = Exact("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("Usage: ctab-build exact [OPTIONS] CONFIG"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--input FILE"), std::string::npos) << help.out;
  const CliRun unreadable = Exact(ShellQuote(testing::ConfigPath("two_delta")) + " --input " +
                                  ShellQuote((dir_ / "none").string()));
  EXPECT_EQ(unreadable.status, 1);
}

}  // namespace
}  // namespace ctab
