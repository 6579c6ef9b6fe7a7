// Helpers for the build integration tests: they run the real ctab-build
// binary (CTAB_BINARY_DIR/builder/tools/ctab-build) as a child process in a
// unique temporary directory, on small configs derived from the shipped
// configs/two_delta.yaml.
#ifndef CTAB_TESTS_INTEGRATION_BUILD_TEST_UTIL_H_
#define CTAB_TESTS_INTEGRATION_BUILD_TEST_UTIL_H_

#include <sys/types.h>

#include <string>
#include <vector>

namespace ctab::testing {

// The ctab-build under test.
std::string CtabBuildPath();

// A fresh directory under $TMPDIR (or /tmp), removed with its contents.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // Names of the entries in the directory, sorted.
  std::vector<std::string> List() const;

 private:
  std::string path_;
};

std::string ReadFileOrDie(const std::string& path);
void WriteFileOrDie(const std::string& path, const std::string& bytes);
bool FileExists(const std::string& path);

// configs/two_delta.yaml with its grid set to `cells` per axis, written to
// `path`; `cell_name` replaces the cell name when not empty (a different
// config hash for foreign-shard tests).
void WriteTwoDeltaConfig(const std::string& path, int cells, const std::string& cell_name = "");

struct RunResult {
  bool exited = false;     // exited normally (else killed by a signal)
  int exit_code = -1;      // when exited
  int term_signal = 0;     // when killed
  bool timed_out = false;  // we killed it after the timeout
  std::string out;
  std::string err;
};

// A child process with stdin from /dev/null and stdout/stderr captured to
// files in `dir`. `env` entries ("K=V") are added to (or replace in) this
// process's environment; SOURCE_DATE_EPOCH=1 is always set so that tables
// of different runs can be compared byte for byte.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& dir,
        const std::vector<std::string>& env = {});
  ~Child();  // kills the child if still running
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  std::string Stderr() const;
  // Polls stderr until it contains `text`, the child exits, or the timeout.
  bool WaitForStderr(const std::string& text, double timeout_s);
  void Signal(int signo);
  RunResult Wait(double timeout_s);

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
  std::string out_path_, err_path_;
};

// Runs to completion (timeout: a generous bound for builds of a few seconds
// on a loaded 2-core machine; a hang fails the test instead of blocking ctest).
RunResult RunProcess(const std::vector<std::string>& argv, const std::string& dir,
                     const std::vector<std::string>& env = {}, double timeout_s = 300);

// `ctab-build ARGS...` through Run.
RunResult RunCtabBuild(const std::vector<std::string>& args, const std::string& dir,
                       const std::vector<std::string>& env = {}, double timeout_s = 300);

// Human-readable summary for assertion messages.
std::string Describe(const RunResult& r);

// prefix + n + suffix, e.g. Numbered("s", 3, ".shard") = "s3.shard". (A
// function of its own: GCC 12 warns falsely, -Wrestrict, on inlined
// "literal" + std::to_string(n).)
std::string Numbered(const std::string& prefix, long n, const std::string& suffix);

// True when `mpirun` is on PATH.
bool HaveMpirun();

}  // namespace ctab::testing

#endif  // CTAB_TESTS_INTEGRATION_BUILD_TEST_UTIL_H_
