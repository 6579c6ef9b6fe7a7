// Runs the built ctab-build as a shell command for the command-line tests,
// capturing its exit status, stdout and stderr (through files in a test's
// own directory).
#ifndef CTAB_TESTS_BUILDER_TOOLS_CLI_RUN_H_
#define CTAB_TESTS_BUILDER_TOOLS_CLI_RUN_H_

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ctab::testing {

inline const std::string& CtabBuildBinary() {
  static const std::string path = std::string(CTAB_BINARY_DIR) + "/builder/tools/ctab-build";
  return path;
}

// 'text' for the shell (test paths never contain a quote). Built with +=
// because GCC 12 warns falsely (-Wrestrict) on "'" + std::string chains.
inline std::string ShellQuote(const std::string& text) {
  std::string q;
  q += '\'';
  q += text;
  q += '\'';
  return q;
}

struct CliRun {
  int status = -1;  // exit status, -1 if the command did not exit normally
  std::string out, err;
};

// `ctab-build ARGS` (ARGS already quoted for the shell), stdin from
// `stdin_path` when given, stdout and stderr through files in `dir`.
inline CliRun RunCtabBuild(const std::string& args, const std::filesystem::path& dir,
                           const std::string& stdin_path = "") {
  std::string cmd = CtabBuildBinary() + " " + args;
  if (!stdin_path.empty()) cmd += " < " + ShellQuote(stdin_path);
  cmd += " > " + ShellQuote((dir / "out").string());
  cmd += " 2> " + ShellQuote((dir / "err").string());
  auto read = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  CliRun r;
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = read(dir / "out");
  r.err = read(dir / "err");
  return r;
}

// A fixture with a directory of its own per test (removed after it) and
// ctab-build run in it.
class CtabBuildCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("ctab_" + std::string(t->test_suite_name()) + "_" + std::to_string(::getpid()) + "_" +
            t->name());
    std::filesystem::create_directories(dir_);
    ASSERT_TRUE(std::filesystem::exists(CtabBuildBinary())) << CtabBuildBinary();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  CliRun Run(const std::string& args, const std::string& stdin_path = "") {
    return RunCtabBuild(args, dir_, stdin_path);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return Path(name);
  }
  static std::string Read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  std::filesystem::path dir_;
};

}  // namespace ctab::testing

#endif  // CTAB_TESTS_BUILDER_TOOLS_CLI_RUN_H_
