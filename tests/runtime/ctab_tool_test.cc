// The `ctab` binary: `query` prints the docs/cell-model.md Section 5 tokens for the
// recorded answers of a golden table, bad lines get `invalid` without
// stopping the stream; `info` describes the table; usage errors exit 2.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

const std::string kCtab = std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab";
const std::string kGolden = std::string(CTAB_SOURCE_DIR) + "/tests/runtime/golden/";

// Runs a shell command; returns its exit status and stdout.
int RunShell(const std::string& cmd, std::string* out) {
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  size_t n;
  out->clear();
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "ctab_tool_test_" + std::to_string(getpid()) + "_" + name;
}

TEST(CtabToolTest, QueryPrintsTheRecordedAnswers) {
  std::ifstream answers(kGolden + "v1_multi.answers");
  const std::string input = TempPath("queries.txt");
  std::ofstream q(input);
  std::vector<std::string> want;
  const char* pairs[3] = {"r0-r1", "r0-r2", "r1-r2"};
  std::string line;
  int n = 0;
  q << "# a comment line\n\n";
  while (n < 100 && std::getline(answers, line)) {
    std::istringstream ls(line);
    double v[9];
    int res;
    unsigned long long mask;
    for (double& x : v) ls >> x;
    ls >> res >> mask;
    // Same numbers, comma separated half of the time.
    for (int i = 0; i < 9; ++i) {
      char b[64];
      std::snprintf(b, sizeof b, "%.17g", v[i]);
      q << b << (i == 8 ? "" : (n % 2 ? ", " : " "));
    }
    q << "\n";
    std::string w = res ? "collision" : "free";
    for (int k = 0; k < 3; ++k) {
      if ((mask >> k) & 1) w += std::string(" ") + pairs[k];
    }
    want.push_back(w);
    if (n == 10) {
      q << "1 2 3\n";
      want.push_back("invalid expected 9 numbers, got 3");
      q << "0 0 -0.7 0 0 -0.7 0 nan -0.7\n";
      want.push_back("invalid not finite: 'nan'");
      q << "0 0 -0.7 5 0 -0.7 0 0 9\n";
      want.push_back("outside r1 r2");
    }
    ++n;
  }
  q.close();
  std::string out;
  ASSERT_EQ(RunShell(kCtab + " query " + kGolden + "v1_multi.ctab --input " + input, &out), 0);
  std::string expected;
  for (const auto& w : want) expected += w + "\n";
  EXPECT_EQ(out, expected);
  // Standard input gives the same bytes.
  std::string out2;
  ASSERT_EQ(RunShell(kCtab + " query " + kGolden + "v1_multi.ctab < " + input, &out2), 0);
  EXPECT_EQ(out2, out);
  std::remove(input.c_str());
}

TEST(CtabToolTest, InfoAndUsage) {
  std::string out;
  ASSERT_EQ(RunShell(kCtab + " info " + kGolden + "v1_5d_folded.ctab", &out), 0);
  for (const char* s : {"format version:  1", "content hash:", "cell:            synthetic",
                        "layout 5d", "split z'", "fold y", "build time:", "builder version: ctab-test 1",
                        "interval_offsets", "in memory: bitmap ", "  summary ",
                        "directory 0\n"}) {
    EXPECT_NE(out.find(s), std::string::npos) << s << "\n" << out;
  }
  EXPECT_EQ(RunShell(kCtab + " --help", &out), 0);
  EXPECT_NE(out.find("query"), std::string::npos);
  EXPECT_EQ(RunShell(kCtab + " query --help", &out), 0);
  EXPECT_NE(out.find("Usage: ctab query"), std::string::npos);
  EXPECT_EQ(RunShell(kCtab + " info --help", &out), 0);
  EXPECT_EQ(RunShell(kCtab + " 2>/dev/null", &out), 2);
  EXPECT_EQ(RunShell(kCtab + " frobnicate 2>/dev/null", &out), 2);
  EXPECT_EQ(RunShell(kCtab + " query 2>/dev/null", &out), 2);
  EXPECT_EQ(RunShell(kCtab + " query x.ctab --bogus 2>/dev/null", &out), 2);
  // A corrupt table: refused with the reason on stderr, exit 1.
  const std::string bad = TempPath("bad.ctab");
  {
    std::ifstream in(kGolden + "v1_6d.ctab", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes[700] ^= 4;
    std::ofstream(bad, std::ios::binary) << bytes;
  }
  EXPECT_EQ(RunShell(kCtab + " info " + bad + " 2>&1", &out), 1);
  EXPECT_NE(out.find("checksum"), std::string::npos) << out;
  EXPECT_EQ(RunShell("echo 0 0 0 0 0 0 | " + kCtab + " query " + bad + " 2>&1", &out), 1);
  std::remove(bad.c_str());
}

}  // namespace
