// The command lines of `ctab` (query, info, serve, help) and `ctab-sim` as
// processes (common/cli): --help on every command exits 0 on stdout,
// `ctab --version`, an unknown option or a value out of its range exits 2
// naming the option on stderr, and `--flag=value` runs exactly as
// `--flag value`. Nothing here starts a DDS participant: every serve and
// ctab-sim run is refused at the command line, or runs in process.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kCtab = std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab";
const std::string kSim = std::string(CTAB_BINARY_DIR) + "/runtime/sim/ctab-sim";
const std::string kCtabBuild = std::string(CTAB_BINARY_DIR) + "/builder/tools/ctab-build";
const std::string kGolden = std::string(CTAB_SOURCE_DIR) + "/tests/runtime/golden/";
const std::string kConfig = std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml";

struct Result {
  int status = -1;
  std::string out, err;
};

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class CommandLineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ctab_command_line_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `binary ARGS` (ARGS as the shell reads them) with stdin from `input`,
  // stdout and stderr through files.
  Result Exec(const std::string& binary, const std::string& args,
              const std::string& input = "/dev/null") {
    const std::string cmd = binary + " " + args + " > '" + (dir_ / "out").string() + "' 2> '" +
                            (dir_ / "err").string() + "' < '" + input + "'";
    const int raw = std::system(cmd.c_str());
    Result r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = Read(dir_ / "out");
    r.err = Read(dir_ / "err");
    return r;
  }
  Result Ctab(const std::string& args) { return Exec(kCtab, args); }

  // A refused command line: exit 2, nothing on stdout, stderr names `what`.
  void ExpectUsageError(const std::string& binary, const std::string& args,
                        const std::string& what) {
    const Result r = Exec(binary, args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << ": stderr does not name " << what
                                                    << ":\n" << r.err;
  }

  fs::path dir_;
};

bool HaveServe() { return CTAB_TEST_HAVE_SERVE != 0; }
bool HaveSim() { return fs::exists(kSim); }

TEST_F(CommandLineTest, TopLevelHelpVersionAndCommands) {
  Result r = Ctab("--help");
  EXPECT_EQ(r.status, 0) << r.err;
  // ci/chaos and ci/demo find serve by this line.
  for (const char* c : {"\n  query ", "\n  info ", "\n  help "}) {
    EXPECT_NE(r.out.find(c), std::string::npos) << c << "\n" << r.out;
  }
  EXPECT_EQ(r.out.find("\n  serve ") != std::string::npos, HaveServe()) << r.out;
  EXPECT_EQ(Ctab("-h").out, r.out);
  EXPECT_EQ(Ctab("help").out, r.out);
  EXPECT_EQ(Ctab("help").status, 0);

  r = Ctab("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, std::string("ctab ") + CTAB_VERSION_STRING + "\n");

  // No command, an unknown one, an unknown top-level option.
  r = Ctab("");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("a command is required"), std::string::npos) << r.err;
  ExpectUsageError(kCtab, "frobnicate", "frobnicate");
  ExpectUsageError(kCtab, "--bogus", "--bogus");
  ExpectUsageError(kCtab, "help frobnicate", "frobnicate");
}

TEST_F(CommandLineTest, EveryCommandHasHelp) {
  std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
      {"query", {"TABLE", "--input"}},
      {"info", {"TABLE", "--trust", "--signature"}},
  };
  if (HaveServe()) {
    commands.push_back(
        {"serve",
         {"--cell", "--table", "--cache", "--domain", "--config", "--expect-config",
          "--max-table-bytes", "--max-version-jump", "--trust", "--max-clients",
          "--max-clients-per-participant", "--client-idle-ms", "--max-query-rate",
          "--max-new-client-rate", "--max-routed-clients", "--routed-overlap-ms", "--realtime",
          "--rt-priority", "--cpu", "--spin-us", "--heap-trim-s", "--malloc-arenas", "--quiet"}});
  }
  for (const auto& [name, options] : commands) {
    for (const char* flag : {" --help", " -h"}) {
      const Result r = Ctab(name + flag);
      EXPECT_EQ(r.status, 0) << name << flag << "\n" << r.err;
      EXPECT_NE(r.out.find("Usage: ctab " + name), std::string::npos) << r.out;
      for (const std::string& o : options) {
        EXPECT_NE(r.out.find(o), std::string::npos) << name << " --help lacks " << o;
      }
      // `ctab help NAME` is the same text.
      EXPECT_EQ(Ctab("help " + name).out, r.out);
    }
  }
  if (HaveSim()) {
    const Result r = Exec(kSim, "--help");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("Usage: ctab-sim"), std::string::npos) << r.out;
    for (const char* o : {"CONFIG", "--table", "--local", "--exact-predictor", "--compare-exact",
                          "--seconds", "--domain", "--config", "--realtime", "--seed",
                          "--shared-zone", "--audit", "--audit-versions", "--budget-us",
                          "--connect-timeout", "--starvation-s"}) {
      EXPECT_NE(r.out.find(o), std::string::npos) << "ctab-sim --help lacks " << o;
    }
  }
}

TEST_F(CommandLineTest, UnknownOptionsAndMissingArguments) {
  const std::string t = kGolden + "v1_multi.ctab";
  ExpectUsageError(kCtab, "query " + t + " --bogus", "--bogus");
  ExpectUsageError(kCtab, "query " + t + " --bogus=1", "--bogus");
  ExpectUsageError(kCtab, "query", "TABLE");
  ExpectUsageError(kCtab, "query " + t + " extra.ctab", "extra.ctab");
  ExpectUsageError(kCtab, "query " + t + " --input", "--input");
  ExpectUsageError(kCtab, "info " + t + " --bogus", "--bogus");
  ExpectUsageError(kCtab, "info", "TABLE");
  ExpectUsageError(kCtab, "info " + t + " --signature x.sig", "--trust");
  if (HaveServe()) {
    ExpectUsageError(kCtab, "serve --cell c --bogus", "--bogus");
    ExpectUsageError(kCtab, "serve", "--cell");
    ExpectUsageError(kCtab, "serve --cell", "--cell");
  }
  if (HaveSim()) {
    ExpectUsageError(kSim, kConfig + " --bogus", "--bogus");
    ExpectUsageError(kSim, "", "CONFIG");
    ExpectUsageError(kSim, kConfig + " --local", "--table");
    ExpectUsageError(kSim, kConfig + " --exact-predictor --table " + t, "--exact-predictor");
    ExpectUsageError(kSim, kConfig + " --exact-predictor --compare-exact", "--exact-predictor");
  }
}

TEST_F(CommandLineTest, ValuesOutOfRangeNameTheOption) {
  // One domain range everywhere: 0..232 (serve took up to 100000).
  std::vector<std::string> bad_domains = {"233", "100000", "-1", "0x10", "1.5", "x", "''"};
  if (HaveServe()) {
    for (const std::string& d : bad_domains) {
      ExpectUsageError(kCtab, "serve --cell c --domain " + d, "--domain");
      ExpectUsageError(kCtab, "serve --cell c --domain=" + d, "--domain");
    }
    for (const char* a : {"--rt-priority 0", "--rt-priority 100", "--rt-priority=x"}) {
      ExpectUsageError(kCtab, std::string("serve --cell c --realtime ") + a, "--rt-priority");
    }
    ExpectUsageError(kCtab, "serve --cell c --realtime --cpu -1", "--cpu");
    // --rt-priority and --cpu need --realtime.
    ExpectUsageError(kCtab, "serve --cell c --rt-priority 50", "--realtime");
    ExpectUsageError(kCtab, "serve --cell c --cpu 0", "--realtime");
    for (const char* o : {"--max-table-bytes", "--max-version-jump", "--max-clients",
                          "--max-clients-per-participant", "--client-idle-ms"}) {
      ExpectUsageError(kCtab, std::string("serve --cell c ") + o + " 0", o);
      ExpectUsageError(kCtab, std::string("serve --cell c ") + o + "=-1", o);
    }
    for (const char* o : {"--max-query-rate", "--max-new-client-rate", "--max-clients"}) {
      ExpectUsageError(kCtab, std::string("serve --cell c ") + o + " 1099511627777", o);
      ExpectUsageError(kCtab, std::string("serve --cell c ") + o + " -1", o);
    }
    ExpectUsageError(kCtab, "serve --cell c --max-table-bytes 18446744073709551616",
                     "--max-table-bytes");
    for (const char* a : {"--max-routed-clients 4097", "--routed-overlap-ms 60001",
                          "--heap-trim-s 86401", "--malloc-arenas 1025", "--malloc-arenas -1",
                          "--spin-us 1000001", "--heap-trim-s=-1"}) {
      const std::string o(a, std::strcspn(a, " ="));
      ExpectUsageError(kCtab, std::string("serve --cell c ") + a, o);
    }
  }
  if (HaveSim()) {
    for (const std::string& d : bad_domains) {
      ExpectUsageError(kSim, kConfig + " --exact-predictor --domain " + d, "--domain");
      ExpectUsageError(kSim, kConfig + " --exact-predictor --domain=" + d, "--domain");
    }
    for (const char* a : {"--seconds 0", "--seconds -1", "--seconds nan", "--seconds inf",
                          "--seconds 1000001", "--budget-us 0", "--budget-us 10000001",
                          "--connect-timeout -1", "--connect-timeout 3601",
                          "--connect-timeout nan", "--seed -1", "--seed 1e3",
                          "--starvation-s -1", "--starvation-s nan", "--starvation-s 1000001"}) {
      const std::string args(a);
      ExpectUsageError(kSim, kConfig + " --exact-predictor " + args, args.substr(0, args.find(' ')));
    }
  }
}

// The exact predictor runs in process: the edge values of --domain and a
// short --seconds are accepted (no participant is created).
TEST_F(CommandLineTest, SimAcceptsTheEdgesOfItsRanges) {
  if (!HaveSim()) GTEST_SKIP() << "ctab-sim not built";
  for (const char* a : {"--domain 232 --seconds 0.05", "--domain=0 --seconds=0.05 --seed=7",
                        "--domain 007 --seconds 5e-2 --seed 7"}) {
    const Result r = Exec(kSim, kConfig + " --exact-predictor " + a);
    EXPECT_EQ(r.status, 0) << a << "\n" << r.err;
    EXPECT_NE(r.out.find("ctab-sim: cell two_delta, 2 robots, "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("queries by the exact predictor"), std::string::npos) << r.out;
  }
}

TEST_F(CommandLineTest, EqualsFormRunsAsTheSeparateForm) {
  const std::string t = kGolden + "v1_multi.ctab";
  const fs::path queries = dir_ / "q.txt";
  {
    std::ifstream answers(kGolden + "v1_multi.answers");
    std::ofstream q(queries);
    std::string line;
    for (int n = 0; n < 50 && std::getline(answers, line); ++n) {
      std::istringstream ls(line);
      for (int i = 0; i < 9; ++i) {
        double v;
        ls >> v;
        q << v << (i == 8 ? "\n" : " ");
      }
    }
  }
  const Result separate = Ctab("query " + t + " --input " + queries.string());
  ASSERT_EQ(separate.status, 0) << separate.err;
  ASSERT_NE(separate.out.find("collision"), std::string::npos) << separate.out;
  EXPECT_EQ(std::count(separate.out.begin(), separate.out.end(), '\n'), 50);
  const Result equals = Ctab("query " + t + " --input=" + queries.string());
  EXPECT_EQ(equals.status, 0) << equals.err;
  EXPECT_EQ(equals.out, separate.out);
  // Option before the table, and standard input: the same answers.
  EXPECT_EQ(Ctab("query --input=" + queries.string() + " " + t).out, separate.out);
  EXPECT_EQ(Exec(kCtab, "query " + t, queries.string()).out, separate.out);
  // A repeated option takes its last value.
  EXPECT_EQ(Ctab("query " + t + " --input /nonexistent --input=" + queries.string()).out,
            separate.out);
  // --input of a missing file: a failure of the run (1), not of the command line.
  const Result missing = Ctab("query " + t + " --input=" + (dir_ / "none.txt").string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("none.txt"), std::string::npos) << missing.err;

  const Result info = Ctab("info " + t);
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("content hash:"), std::string::npos);

  // info --trust / --signature with a real key: no signature file, so
  // `signature: none` and exit 1, the same in both spellings.
  if (!fs::exists(kCtabBuild)) GTEST_SKIP() << "ctab-build not built";
  const fs::path key = dir_ / "k";
  ASSERT_EQ(Exec(kCtabBuild, "keygen --out " + key.string() + " --comment test").status, 0);
  const fs::path pub = dir_ / "k.pub";
  const fs::path sig = dir_ / "other.sig";
  const Result trust = Ctab("info " + t + " --trust " + pub.string() + " --signature " + sig.string());
  EXPECT_EQ(trust.status, 1) << trust.err;
  EXPECT_NE(trust.out.find("signature file:  " + sig.string()), std::string::npos) << trust.out;
  EXPECT_NE(trust.out.find("signature:       none"), std::string::npos) << trust.out;
  const Result trust_eq = Ctab("info " + t + " --trust=" + pub.string() + " --signature=" + sig.string());
  EXPECT_EQ(trust_eq.status, trust.status);
  EXPECT_EQ(trust_eq.out, trust.out);
  // A --trust that holds no key is a bad value (2), named.
  ExpectUsageError(kCtab, "info " + t + " --trust=" + (dir_ / "none.pub").string(), "--trust");
}

}  // namespace
