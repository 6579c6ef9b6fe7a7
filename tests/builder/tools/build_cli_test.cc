// The command lines of ctab-build (common/cli on CLI11): for every command
// --help exits 0 with its usage on stdout, an unknown option and a bad
// value exit 2 naming the option, `--flag=value` means `--flag value`; the
// shared options have one range everywhere; the top level has --help,
// --version and named errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/builder/tools/cli_run.h"

namespace ctab {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::ShellQuote;

const std::string kConfig = std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml";

// Every command and, where it has one, a ranged option with a value out
// of its range (the rest of the line is valid as far as parsing goes).
struct CommandCase {
  const char* name;
  const char* bad_option;  // nullptr: the command has no ranged option
  const char* bad_value;
};
const CommandCase kCommands[] = {
    {"build", "--threads", "4097"}, {"shard", "--shard", "2/2"},
    {"merge", "--layout", "3d"},    {"report", "--compressor", "gzip"},
    {"verify", "--samples", "-1"},  {"exact", nullptr, nullptr},
    {"batch", "--verify", "0"},     {"catalogue", nullptr, nullptr},
    {"keygen", nullptr, nullptr},   {"sign", "--version", "0"},
#ifdef CTAB_TEST_WITH_PUBLISH
    {"publish", "--domain", "233"},
#endif
};

class BuildCliTest : public testing::CtabBuildCliTest {
 protected:
  // two_delta at 8 cells per axis: a build of a fraction of a second.
  std::string TinyConfig() {
    std::string text = Read(kConfig);
    const std::string grid = "cells: [16, 16, 16]";
    const size_t at = text.find(grid);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) text.replace(at, grid.size(), "cells: [8, 8, 8]");
    return Write("tiny.yaml", text);
  }

  // Help is read on a terminal: no line beyond 80 columns (option help is
  // wrapped by common/cli).
  static void ExpectFitsTerminal(const std::string& help) {
    std::istringstream in(help);
    for (std::string line; std::getline(in, line);) EXPECT_LE(line.size(), 80u) << line;
  }
};

TEST_F(BuildCliTest, EveryCommandHasHelp) {
  for (const CommandCase& c : kCommands) {
    SCOPED_TRACE(c.name);
    const CliRun r = Run(std::string(c.name) + " --help");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("Usage: ctab-build " + std::string(c.name) + " [OPTIONS]"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("-h,--help"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
    ExpectFitsTerminal(r.out);
    // The same text from `ctab-build help COMMAND` and `-h`.
    EXPECT_EQ(Run(std::string("help ") + c.name).out, r.out);
    EXPECT_EQ(Run(std::string(c.name) + " -h").out, r.out);
  }
}

TEST_F(BuildCliTest, UnknownOptionExitsTwoNamingIt) {
  for (const CommandCase& c : kCommands) {
    SCOPED_TRACE(c.name);
    const CliRun r = Run(std::string(c.name) + " x --no-such-option");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--no-such-option"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("ctab-build " + std::string(c.name) + " --help"), std::string::npos)
        << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST_F(BuildCliTest, BadValueExitsTwoNamingTheOption) {
  for (const CommandCase& c : kCommands) {
    if (c.bad_option == nullptr) continue;
    SCOPED_TRACE(c.name);
    for (const std::string& form : {std::string(c.bad_option) + " " + c.bad_value,
                                    std::string(c.bad_option) + "=" + c.bad_value}) {
      const CliRun r = Run(std::string(c.name) + " x y " + form);
      EXPECT_EQ(r.status, 2) << form << ": " << r.err;
      EXPECT_NE(r.err.find(std::string(c.bad_option) + ":"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(c.bad_value), std::string::npos) << r.err;
      EXPECT_EQ(r.out, "");
    }
  }
}

TEST_F(BuildCliTest, MissingArgumentsAndValuesExitTwo) {
  EXPECT_EQ(Run("build").status, 2);
  const CliRun no_output = Run("build " + ShellQuote(kConfig));
  EXPECT_EQ(no_output.status, 2);
  EXPECT_NE(no_output.err.find("--output is required"), std::string::npos) << no_output.err;
  const CliRun no_value = Run("exact " + ShellQuote(kConfig) + " --input");
  EXPECT_EQ(no_value.status, 2);
  EXPECT_NE(no_value.err.find("--input"), std::string::npos) << no_value.err;
  EXPECT_EQ(Run("shard " + ShellQuote(kConfig) + " -o x.shard").status, 2);  // no --shard
  const CliRun serve = Run("shard " + ShellQuote(kConfig) + " --serve 4");
  EXPECT_EQ(serve.status, 2);
  EXPECT_NE(serve.err.find("--progress-fd"), std::string::npos) << serve.err;
  const CliRun mpi = Run("build " + ShellQuote(kConfig) + " -o t.ctab --mpi --processes 2");
  EXPECT_EQ(mpi.status, 2);
  EXPECT_NE(mpi.err.find("--mpi"), std::string::npos) << mpi.err;
  EXPECT_EQ(Run("sign t.ctab --key k --cell c").status, 2);  // no --version
  EXPECT_EQ(Run("catalogue d --json --csv").status, 2);
}

// One range per shared option, the same message in every command.
TEST_F(BuildCliTest, SharedOptionsHaveOneRange) {
  std::string message;
  for (const char* command : {"build", "shard", "batch", "report"}) {
    SCOPED_TRACE(command);
    const CliRun r = Run(std::string(command) + " x --threads 4097");
    EXPECT_EQ(r.status, 2);
    // "ctab-build COMMAND: MESSAGE\n...": the message, without the command.
    const std::string line = r.err.substr(0, r.err.find('\n'));
    const std::string first_line = line.substr(line.find(':') + 1);
    if (message.empty()) message = first_line;
    EXPECT_EQ(first_line, message);
    EXPECT_NE(r.err.find("0..4096"), std::string::npos) << r.err;
  }
  for (const char* command : {"build", "batch"}) {
    SCOPED_TRACE(command);
    EXPECT_EQ(Run(std::string(command) + " x --shards 0").status, 2);
    EXPECT_EQ(Run(std::string(command) + " x --shards 1048577").status, 2);
    EXPECT_EQ(Run(std::string(command) + " x --processes 1025").status, 2);
  }
  // Decimal only: CLI11 alone would read 0x10 as 16 and 010 as 8.
  const CliRun hex = Run("build x -o t --threads 0x10");
  EXPECT_EQ(hex.status, 2);
  EXPECT_NE(hex.err.find("not a decimal integer"), std::string::npos) << hex.err;
  EXPECT_EQ(Run("verify x y --seed -1").status, 2);
  EXPECT_EQ(Run("verify x y --seed 18446744073709551616").status, 2);
}

TEST_F(BuildCliTest, TopLevelHelpVersionAndErrors) {
  const CliRun help = Run("--help");
  EXPECT_EQ(help.status, 0);
  ExpectFitsTerminal(help.out);
  // ci/demo finds commands by "^  NAME " in this listing.
  for (const CommandCase& c : kCommands) {
    EXPECT_NE(help.out.find("\n  " + std::string(c.name) + " "), std::string::npos) << c.name;
  }
  EXPECT_EQ(Run("help").out, help.out);
  EXPECT_EQ(Run("-h").out, help.out);

  const CliRun version = Run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.out, std::string("ctab-build ") + CTAB_VERSION_STRING + "\n");

  const CliRun none = Run("");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("COMMAND"), std::string::npos) << none.err;
  const CliRun unknown = Run("bogus");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("bogus"), std::string::npos) << unknown.err;
  const CliRun help_unknown = Run("help bogus");
  EXPECT_EQ(help_unknown.status, 2);
  EXPECT_NE(help_unknown.err.find("bogus"), std::string::npos) << help_unknown.err;
}

// `--flag=value` and `--flag value` (and the short and long spellings) build
// the same bytes; the flags take effect (another layout, other bytes).
TEST_F(BuildCliTest, EqualsAndSpaceFormsBuildTheSameTable) {
  const std::string config = ShellQuote(TinyConfig());
  // The build time is the one field that differs between runs: fixed here.
  ASSERT_EQ(setenv("SOURCE_DATE_EPOCH", "1700000000", 1), 0);
  const CliRun spaced =
      testing::RunCtabBuild("build " + config + " -o " + ShellQuote(Path("a.ctab")) +
                                " --layout 5d --threads 1 --shards 2 --cells two --symmetry off -q",
                            dir_);
  ASSERT_EQ(spaced.status, 0) << spaced.err;
  const CliRun equals = testing::RunCtabBuild(
      "build " + config + " --output=" + ShellQuote(Path("b.ctab")) +
          " --layout=5d --threads=1 --shards=2 --cells=two --symmetry=off --quiet",
      dir_);
  ASSERT_EQ(equals.status, 0) << equals.err;
  const CliRun other =
      testing::RunCtabBuild("build " + config + " --out " + ShellQuote(Path("c.ctab")) +
                                " --threads=1 --shards=2 --cells=two --symmetry=off --quiet",
                            dir_);
  ASSERT_EQ(other.status, 0) << other.err;
  const std::string a = Read(Path("a.ctab")), b = Read(Path("b.ctab")), c = Read(Path("c.ctab"));
  unsetenv("SOURCE_DATE_EPOCH");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);  // 5d against the config's 4d
}

TEST_F(BuildCliTest, EqualsAndSpaceFormsAnswerTheSame) {
  const std::string queries =
      Write("q.txt", "0 0 -0.7 0 0 -0.7\n0.35 0 -0.7 -0.35 0 -0.7\n0.5 0 -0.7 0 0 -0.7\n");
  const CliRun spaced = Run("exact " + ShellQuote(kConfig) + " --input " + ShellQuote(queries));
  const CliRun equals = Run("exact " + ShellQuote(kConfig) + " --input=" + ShellQuote(queries));
  const CliRun piped = Run("exact " + ShellQuote(kConfig) + " --input -", queries);
  ASSERT_EQ(spaced.status, 0) << spaced.err;
  EXPECT_EQ(spaced.out, "free\ncollision left-right\noutside left\n");
  EXPECT_EQ(equals.status, 0) << equals.err;
  EXPECT_EQ(equals.out, spaced.out);
  EXPECT_EQ(piped.out, spaced.out);

  const CliRun built =
      Run("build " + ShellQuote(TinyConfig()) + " -o " + ShellQuote(Path("t.ctab")) + " --quiet");
  ASSERT_EQ(built.status, 0) << built.err;
  const std::string verify =
      "verify " + ShellQuote(Path("tiny.yaml")) + " " + ShellQuote(Path("t.ctab")) + " ";
  const CliRun v1 = Run(verify + "--samples 3000 --boundary 100 --motions 10 --steps 50 --seed 3");
  const CliRun v2 = Run(verify + "--samples=3000 --boundary=100 --motions=10 --steps=50 --seed=3");
  const CliRun v3 = Run(verify + "--samples=3000 --boundary=100 --motions=10 --steps=50 --seed=4");
  ASSERT_EQ(v1.status, 0) << v1.out << v1.err;
  EXPECT_EQ(v2.out, v1.out);
  EXPECT_NE(v1.out.find("uniform:  3000 queries"), std::string::npos) << v1.out;
  EXPECT_NE(v3.out, v1.out);  // the seed is read
}

}  // namespace
}  // namespace ctab
