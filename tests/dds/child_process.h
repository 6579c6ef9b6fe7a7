// A child process for the DDS tests (`ctab serve`, `ctab-build publish`):
// started with posix_spawn, stdout and stderr to a log file, and never left
// behind: the destructor kills (SIGKILL) and reaps one still running. A test
// that wants a clean exit calls Terminate() and checks its status.
#ifndef CTAB_TESTS_DDS_CHILD_PROCESS_H_
#define CTAB_TESTS_DDS_CHILD_PROCESS_H_

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern char** environ;

namespace ctab::dds::testing {

class ChildProcess {
 public:
  // args[0] is the binary's path. running() is false if the spawn failed.
  // env: "NAME=value" entries set in the child on top of this process's
  // environment (e.g. CTAB_DDS_IDENTITY for configs/dds-secure.xml).
  ChildProcess(std::vector<std::string> args, const std::string& log,
               std::vector<std::string> env = {}) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<char*> envp;
    for (auto& e : env) envp.push_back(e.data());
    for (char** e = environ; *e != nullptr; ++e) {
      bool overridden = false;
      for (const auto& o : env) {
        const size_t eq = o.find('=');
        overridden |= std::strncmp(*e, o.c_str(), eq + 1) == 0;
      }
      if (!overridden) envp.push_back(*e);
    }
    envp.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() { Kill(); }

  // SIGKILL and reap (a crash, as far as the child can tell).
  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    Wait();
  }
  // SIGTERM, then the exit status (-1 if it did not exit normally).
  int Terminate() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    return Wait();
  }
  // Waits for the child to end by itself; its exit status, -1 if it did not
  // exit normally or was not running.
  int Wait() {
    if (pid_ <= 0) return -1;
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
};

// The whole of a file a child wrote (its log), "" if it cannot be read.
inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_CHILD_PROCESS_H_
