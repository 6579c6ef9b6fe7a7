#include "tests/integration/build_test_util.h"

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace ctab::testing {
namespace {

// How often Wait/WaitForStderr look at the child: fine-grained enough to
// keep tests quick, coarse enough to cost nothing.
constexpr auto kPoll = std::chrono::milliseconds(20);

[[noreturn]] void Die(const std::string& what) { throw std::runtime_error(what); }

}  // namespace

std::string CtabBuildPath() { return std::string(CTAB_BINARY_DIR) + "/builder/tools/ctab-build"; }

TempDir::TempDir() {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern =
      std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ctab-itest-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr) Die("mkdtemp failed: " + pattern);
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::vector<std::string> TempDir::List() const {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(path_)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string ReadFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Die("cannot read " + path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteFileOrDie(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) Die("cannot write " + path);
}

bool FileExists(const std::string& path) { return std::filesystem::exists(path); }

void WriteTwoDeltaConfig(const std::string& path, int cells, const std::string& cell_name) {
  std::string text = ReadFileOrDie(std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml");
  const std::string n = std::to_string(cells);
  const std::regex grid(R"(cells:\s*\[[^\]]*\])");
  if (!std::regex_search(text, grid)) Die("configs/two_delta.yaml has no grid cells line");
  text = std::regex_replace(text, grid, "cells: [" + n + ", " + n + ", " + n + "]");
  if (!cell_name.empty()) {
    const std::regex cell(R"(^cell:\s*\S+)", std::regex::multiline);
    text = std::regex_replace(text, cell, "cell: " + cell_name);
  }
  WriteFileOrDie(path, text);
}

Child::Child(const std::vector<std::string>& argv, const std::string& dir,
             const std::vector<std::string>& env) {
  static int counter = 0;
  const std::string tag = std::to_string(getpid()) + "-" + std::to_string(++counter);
  out_path_ = dir + "/.child-" + tag + ".out";
  err_path_ = dir + "/.child-" + tag + ".err";
  // Build argv and envp before fork (the child only calls async-signal-safe
  // functions: gtest may run threads).
  std::vector<std::string> envs;
  std::vector<std::string> extra = env;
  extra.push_back("SOURCE_DATE_EPOCH=1");
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e;
    const std::string key = kv.substr(0, kv.find('='));
    bool replaced = false;
    for (const std::string& x : extra) replaced |= x.substr(0, x.find('=')) == key;
    if (!replaced) envs.push_back(kv);
  }
  for (const std::string& x : extra) envs.push_back(x);
  std::vector<char*> cargv, cenv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  for (const std::string& e : envs) cenv.push_back(const_cast<char*>(e.c_str()));
  cenv.push_back(nullptr);
  const int in = open("/dev/null", O_RDONLY | O_CLOEXEC);
  const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err = open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (in < 0 || out < 0 || err < 0) Die("cannot open child stdio files in " + dir);
  pid_ = fork();
  if (pid_ < 0) Die("fork failed");
  if (pid_ == 0) {
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    if (chdir(dir.c_str()) != 0) _exit(126);
    // The child runs in its own process group so that a signal the test
    // sends reaches only it (and whatever it forwards), as with `kill PID`.
    setpgid(0, 0);
    execvpe(cargv[0], cargv.data(), cenv.data());
    _exit(127);
  }
  close(in);
  close(out);
  close(err);
}

Child::~Child() {
  if (pid_ > 0 && !reaped_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
  }
}

std::string Child::Stderr() const {
  std::ifstream in(err_path_, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool Child::WaitForStderr(const std::string& text, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (Stderr().find(text) != std::string::npos) return true;
    if (!reaped_ && waitpid(pid_, &status_, WNOHANG) == pid_) reaped_ = true;
    if (reaped_) return Stderr().find(text) != std::string::npos;
    std::this_thread::sleep_for(kPoll);
  }
  return false;
}

void Child::Signal(int signo) {
  if (!reaped_) kill(pid_, signo);
}

RunResult Child::Wait(double timeout_s) {
  RunResult r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!reaped_) {
    if (waitpid(pid_, &status_, WNOHANG) == pid_) {
      reaped_ = true;
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status_, 0);
      reaped_ = true;
      r.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(kPoll);
  }
  r.exited = WIFEXITED(status_);
  r.exit_code = r.exited ? WEXITSTATUS(status_) : -1;
  r.term_signal = WIFSIGNALED(status_) ? WTERMSIG(status_) : 0;
  r.out = ReadFileOrDie(out_path_);
  r.err = Stderr();
  return r;
}

RunResult RunProcess(const std::vector<std::string>& argv, const std::string& dir,
                     const std::vector<std::string>& env, double timeout_s) {
  Child child(argv, dir, env);
  return child.Wait(timeout_s);
}

RunResult RunCtabBuild(const std::vector<std::string>& args, const std::string& dir,
                       const std::vector<std::string>& env, double timeout_s) {
  std::vector<std::string> argv = {CtabBuildPath()};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProcess(argv, dir, env, timeout_s);
}

std::string Describe(const RunResult& r) {
  std::string s = r.timed_out ? "timed out; "
                  : r.exited  ? "exit code " + std::to_string(r.exit_code) + "; "
                              : "killed by signal " + std::to_string(r.term_signal) + "; ";
  return s + "stderr:\n" + r.err + "stdout:\n" + r.out;
}

std::string Numbered(const std::string& prefix, long n, const std::string& suffix) {
  char digits[24];
  std::snprintf(digits, sizeof digits, "%ld", n);
  return prefix + digits + suffix;
}

bool HaveMpirun() {
  const char* path = std::getenv("PATH");
  std::string p = path != nullptr ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = std::min(p.find(':', start), p.size());
    const std::string candidate = p.substr(start, end - start) + "/mpirun";
    if (access(candidate.c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace ctab::testing
