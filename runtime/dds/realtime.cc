#include "runtime/dds/realtime.h"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstring>

namespace ctab::dds {

Status EnterRealtime(const RealtimeOptions& o, std::string* summary) {
  const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
  if (o.priority < lo || o.priority > hi) {
    return Status::InvalidArgument("real-time priority " + std::to_string(o.priority) +
                                   " outside SCHED_FIFO's " + std::to_string(lo) + ".." +
                                   std::to_string(hi));
  }
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (o.cpu < -1 || (o.cpu >= 0 && o.cpu >= cpus) || o.cpu >= CPU_SETSIZE) {
    return Status::InvalidArgument("cpu " + std::to_string(o.cpu) + " not online (0.." +
                                   std::to_string(cpus - 1) + ")");
  }
  // Affinity first: it needs no privilege and is undone if a later step fails.
  cpu_set_t old_set;
  CPU_ZERO(&old_set);
  sched_getaffinity(0, sizeof old_set, &old_set);
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      return Status::IoError("cannot pin to cpu " + std::to_string(o.cpu) + ": " +
                             std::strerror(errno));
    }
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int e = errno;
    sched_setaffinity(0, sizeof old_set, &old_set);
    return Status::IoError(std::string("mlockall: ") + std::strerror(e) +
                           " (needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK, ulimit -l)");
  }
  sched_param sp{};
  sp.sched_priority = o.priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    const int e = errno;
    munlockall();
    sched_setaffinity(0, sizeof old_set, &old_set);
    return Status::IoError("SCHED_FIFO priority " + std::to_string(o.priority) + ": " +
                           std::strerror(e) +
                           " (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= the priority, ulimit -r)");
  }
  if (summary != nullptr) {
    *summary = "real-time: SCHED_FIFO priority " + std::to_string(o.priority) +
               ", memory locked" + (o.cpu >= 0 ? ", pinned to cpu " + std::to_string(o.cpu) : "");
  }
  return Status::Ok();
}

}  // namespace ctab::dds
