// `ctab ask` against a `ctab serve` on loopback prints exactly what
// `ctab query` prints for the same table and input: a few hundred queries
// with free and colliding answers (several pair combinations), outside
// answers, malformed lines and comments. A query left unanswered (here: a
// server whose rate limit refuses most of them) prints "unknown ... (hold)"
// and the exit code is 1; without a server it says so and fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using testing::Bin;
using testing::ChildProcess;
using testing::ReadFile;


// Runs a shell command line (bounded by timeout(1)); its exit status.
int Shell(const std::string& cmd) {
  const int st = std::system(("timeout 300 " + cmd).c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string Q(const std::string& s) { return "'" + s + "'"; }

// Uniform in [lo, hi) from a 64-bit LCG.
double Uniform(uint64_t* s, double lo, double hi) {
  *s = *s * 6364136223846793005ull + 1442695040888963407ull;
  return lo + (hi - lo) * static_cast<double>(*s >> 11) / 9007199254740992.0;
}

TEST(AskCliTest, SameAnswersAsQuery) {
  testing::UseProcessTag();
  const std::string domain = "121";
  const std::string config = testing::LoopbackConfig();
  const fs::path dir = testing::ScratchDir("ctab_dds_ask", /*per_test=*/false);
  // Three robots, three pairs (tests/runtime/golden): both answers and
  // several pair combinations inside the workspaces.
  const std::string table = std::string(CTAB_SOURCE_DIR) + "/tests/runtime/golden/v1_multi.ctab";
  const double box[3][6] = {{-0.4, 0.4, -0.3, 0.35, -0.9, -0.5},
                            {-0.45, 0.43, -0.32, 0.35, -0.9, -0.49},
                            {-0.5, 0.46, -0.34, 0.35, -0.9, -0.48}};
  std::ostringstream in;
  in.precision(17);
  in << "# inside the workspaces\n";
  uint64_t s = 7;
  for (int i = 0; i < 300; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int a = 0; a < 3; ++a) in << Uniform(&s, box[r][2 * a], box[r][2 * a + 1]) << (r == 2 && a == 2 ? "\n" : " ");
    }
  }
  in << "\n# around them: some robots outside\n";
  for (int i = 0; i < 40; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int a = 0; a < 3; ++a) {
        const double w = box[r][2 * a + 1] - box[r][2 * a];
        in << Uniform(&s, box[r][2 * a] - 0.3 * w, box[r][2 * a + 1] + 0.3 * w) << (r == 2 && a == 2 ? "\n" : ",");
      }
    }
  }
  in << "1 2 3\n0 0 -0.7 0 0 -0.7 0 0 nan\nnot a number at all\n";
  const fs::path input = dir / "in.txt";
  std::ofstream(input) << in.str();

  const fs::path log = dir / "serve.log";
  ChildProcess server({Bin("runtime/tools/ctab"), "serve", "--cell", "synthetic", "--table", table,
                       "--domain", domain, "--config", config},
                      log.string());
  ASSERT_TRUE(server.running());
  const std::string ctab = Q(Bin("runtime/tools/ctab"));
  ASSERT_EQ(Shell(ctab + " query " + Q(table) + " --input " + Q(input.string()) + " > " +
                Q((dir / "query.txt").string())),
            0);
  ASSERT_EQ(Shell(ctab + " ask --cell synthetic --input " + Q(input.string()) + " --domain " + domain +
                " --config " + Q(config) + " --wait 20000 --deadline 5000 > " +
                Q((dir / "ask.txt").string()) + " 2> " + Q((dir / "ask.err").string())),
            0)
      << ReadFile(dir / "ask.err") << ReadFile(log);
  const std::string want = ReadFile(dir / "query.txt"), got = ReadFile(dir / "ask.txt");
  EXPECT_EQ(got, want);
  // The input exercises every kind of answer.
  std::map<std::string, int> kinds;
  std::istringstream lines(want);
  for (std::string line; std::getline(lines, line);) ++kinds[line.substr(0, line.find(' '))];
  EXPECT_EQ(kinds["free"] + kinds["collision"] + kinds["outside"] + kinds["invalid"], 343);
  EXPECT_GE(kinds["free"], 30);
  EXPECT_GE(kinds["collision"], 100);
  EXPECT_GE(kinds["outside"], 10);
  EXPECT_EQ(kinds["invalid"], 3);
  EXPECT_EQ(server.Terminate(), 0);

  // A server that answers about 10 queries a second: most of 40 queries
  // asked with a 20 ms deadline get no reply.
  {
    ChildProcess slow({Bin("runtime/tools/ctab"), "serve", "--cell", "synthetic", "--table", table,
                       "--domain", domain, "--config", config, "--max-query-rate", "10"},
                      (dir / "slow.log").string());
    ASSERT_TRUE(slow.running());
    std::istringstream all(in.str());
    std::ostringstream few;
    std::string line;
    std::getline(all, line);  // the comment
    for (int i = 0; i < 40 && std::getline(all, line);) few << line << "\n", ++i;
    std::ofstream(dir / "few.txt") << few.str();
    ASSERT_EQ(Shell(ctab + " query " + Q(table) + " --input " + Q((dir / "few.txt").string()) + " > " +
                  Q((dir / "few_query.txt").string())),
              0);
    EXPECT_EQ(Shell(ctab + " ask --cell synthetic --input " + Q((dir / "few.txt").string()) +
                  " --domain " + domain + " --config " + Q(config) +
                  " --wait 20000 --deadline 20 > " + Q((dir / "few_ask.txt").string()) + " 2> " +
                  Q((dir / "few_ask.err").string())),
              1);
    std::istringstream asked(ReadFile(dir / "few_ask.txt")), wanted(ReadFile(dir / "few_query.txt"));
    int unknown = 0, same = 0;
    std::string a, w;
    while (std::getline(wanted, w)) {
      ASSERT_TRUE(std::getline(asked, a));
      if (a == "unknown no reply within 20 ms (hold)") {
        ++unknown;
      } else {
        EXPECT_EQ(a, w);  // an answer is the right one
        ++same;
      }
    }
    EXPECT_FALSE(std::getline(asked, a));
    EXPECT_GT(unknown, 0);
    EXPECT_NE(ReadFile(dir / "few_ask.err").find(std::to_string(unknown) + " of 40 queries unanswered"),
              std::string::npos)
        << ReadFile(dir / "few_ask.err");
  }

  // No server: a clear error, exit 1, nothing on stdout.
  EXPECT_EQ(Shell(ctab + " ask --cell synthetic --input " + Q(input.string()) + " --domain " + domain +
                " --config " + Q(config) + " --wait 500 > " + Q((dir / "none.txt").string()) +
                " 2> " + Q((dir / "none.err").string())),
            1);
  EXPECT_EQ(ReadFile(dir / "none.txt"), "");
  EXPECT_NE(ReadFile(dir / "none.err").find("no server of cell 'synthetic' answers"), std::string::npos)
      << ReadFile(dir / "none.err");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ctab::dds
