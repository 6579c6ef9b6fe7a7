// Ctrl-C for long builds: InstallInterruptHandler() makes the first SIGINT
// (or SIGTERM) set a process-wide flag that InterruptRequested() returns, so
// a build stops between blocks and the command exits with
// kInterruptedExitCode without writing a table. A second SIGINT restores the
// default action and re-raises it: the process dies at once.
#ifndef CTAB_BUILDER_DISTRIBUTE_INTERRUPT_H_
#define CTAB_BUILDER_DISTRIBUTE_INTERRUPT_H_

namespace ctab {

// 128 + SIGINT: what a shell reports for a command stopped by Ctrl-C.
inline constexpr int kInterruptedExitCode = 130;

// Installs the SIGINT/SIGTERM handlers described above. Call once from a
// command's main path (the handler and the flag are process-wide by nature:
// a signal handler can reach nothing else). `announce` prints one line on
// stderr at the first signal; workers that run quiet pass false.
void InstallInterruptHandler(bool announce);

// True once an interrupt arrived (or RequestInterrupt() was called).
// Async-signal-safe, thread-safe.
bool InterruptRequested();

// Sets the flag as a signal would (for a parent that cancels on its own).
void RequestInterrupt();

}  // namespace ctab

#endif  // CTAB_BUILDER_DISTRIBUTE_INTERRUPT_H_
