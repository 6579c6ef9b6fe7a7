#include "builder/distribute/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

namespace ctab {
namespace {

// The flag a signal handler sets; lock-free so the handler may touch it.
std::atomic<bool> g_interrupted{false};
std::atomic<bool> g_announce{true};
static_assert(std::atomic<bool>::is_always_lock_free);

void WriteStderr(const char* text) {
  // write(2) is async-signal-safe; a short write of a diagnostic is harmless.
  ssize_t ignored = write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

void OnInterrupt(int signo) {
  if (g_interrupted.exchange(true)) {
    // Second signal: give up at once with the signal's default action.
    if (g_announce.load()) WriteStderr("\nctab-build: interrupted again; quitting now\n");
    signal(signo, SIG_DFL);
    raise(signo);
    return;
  }
  if (g_announce.load()) {
    WriteStderr(
        "\nctab-build: interrupted; stopping (no table will be written; "
        "press Ctrl-C again to quit at once)\n");
  }
}

}  // namespace

void InstallInterruptHandler(bool announce) {
  g_announce.store(announce);
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  // SA_RESTART: file I/O in the build should not fail with EINTR; the
  // build notices the flag at its next poll.
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool InterruptRequested() { return g_interrupted.load(); }

void RequestInterrupt() { g_interrupted.store(true); }

}  // namespace ctab
