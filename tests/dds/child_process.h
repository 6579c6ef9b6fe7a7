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

#include <string>
#include <vector>

extern char** environ;

namespace ctab::dds::testing {

class ChildProcess {
 public:
  // args[0] is the binary's path. running() is false if the spawn failed.
  ChildProcess(std::vector<std::string> args, const std::string& log) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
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

 private:
  pid_t pid_ = -1;
};

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_CHILD_PROCESS_H_
