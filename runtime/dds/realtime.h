// Real-time mode for a process on the 1 kHz control path (`ctab serve
// --realtime`, a Client with ClientOptions::realtime): SCHED_FIFO at a priority, every page locked in memory
// (mlockall, current and future: no page fault on the query path once
// warm), and optionally pinned to one CPU. Called on the main thread before
// any other thread exists, so every thread created later (Cyclone's receive
// and lease threads, the server's query and version threads) inherits the
// policy, the priority and the affinity.
//
// Without the privilege (CAP_SYS_NICE or an RLIMIT_RTPRIO of at least the
// priority; CAP_IPC_LOCK or an RLIMIT_MEMLOCK above the process size) it
// fails, names the step that failed and what it needs, and changes
// nothing: a process never runs half real-time without saying so.
#ifndef CTAB_RUNTIME_DDS_REALTIME_H_
#define CTAB_RUNTIME_DDS_REALTIME_H_

#include <sched.h>

#include <string>
#include <vector>

#include "common/status.h"

namespace ctab::dds {

struct RealtimeOptions {
  int priority = 80;  // SCHED_FIFO priority, 1..99
  int cpu = -1;       // pin to this CPU; -1: any
};

// The calling thread's scheduling before EnterRealtime, for LeaveRealtime.
struct RealtimePrevious {
  bool entered = false;  // EnterRealtime succeeded with this record
  int policy = SCHED_OTHER;
  sched_param param{};
  cpu_set_t affinity{};
};

// On success *summary says what was set (for the log line) and *previous
// (may be nullptr) what LeaveRealtime restores.
Status EnterRealtime(const RealtimeOptions& options, std::string* summary,
                     RealtimePrevious* previous = nullptr);
// Undoes a successful EnterRealtime on the same thread (policy, priority,
// affinity; memory unlocked). Threads created meanwhile keep what they
// inherited. No-op if previous.entered is false.
void LeaveRealtime(const RealtimePrevious& previous);

// One thread of this process, as the kernel schedules it.
struct ThreadScheduling {
  int tid = 0;
  std::string name;  // /proc/self/task/TID/comm
  int policy = -1;   // SCHED_OTHER, SCHED_FIFO, ...
  int priority = 0;
};
std::vector<ThreadScheduling> ProcessThreads();

// The ids of this process's threads now.
std::vector<int> ThreadIds();

// Ok if every thread of this process that is not in `before` (taken with
// ThreadIds() before the DDS domain was started: Cyclone names its threads
// only once they run, so new ones are found by id) and every thread named
// like one of Cyclone DDS's own (recv, recvUC, recvMC, tev, dq.builtins,
// dq.user, gc, lease, xmit.user, fsm: a domain started earlier) runs
// SCHED_FIFO; else kUnsupported naming the first that does not (a domain
// created before real-time mode was entered keeps its threads as they
// were). *count (may be nullptr) gets how many were checked.
Status CheckCycloneThreadsRealtime(const std::vector<int>& before, int* count);

// Ok unless the Cyclone XML at config_path schedules a thread SCHED_FIFO
// (<Scheduling><Class>realtime</Class><Priority>N</Priority>, as
// configs/dds-realtime.xml does) at a priority this process may not use:
// then kUnsupported naming the file, the priority and what is needed.
// Cyclone itself aborts the process when it cannot create such a thread,
// so this runs before the domain is created. Probed by starting a thread at
// that policy and priority, the way Cyclone will.
Status CheckConfigScheduling(const std::string& config_path);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_REALTIME_H_
