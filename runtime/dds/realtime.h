// Real-time mode for a process on the 1 kHz control path (`ctab serve
// --realtime`): SCHED_FIFO at a priority, every page locked in memory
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

#include <string>

#include "common/status.h"

namespace ctab::dds {

struct RealtimeOptions {
  int priority = 80;  // SCHED_FIFO priority, 1..99
  int cpu = -1;       // pin to this CPU; -1: any
};

// On success *summary says what was set (for the log line).
Status EnterRealtime(const RealtimeOptions& options, std::string* summary);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_REALTIME_H_
