#include "runtime/dds/realtime.h"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace ctab::dds {

Status EnterRealtime(const RealtimeOptions& o, std::string* summary, RealtimePrevious* previous) {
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
  int old_policy = sched_getscheduler(0);
  sched_param old_param{};
  sched_getparam(0, &old_param);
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
  if (previous != nullptr) {
    previous->entered = true;
    previous->policy = old_policy < 0 ? SCHED_OTHER : old_policy;
    previous->param = old_param;
    previous->affinity = old_set;
  }
  if (summary != nullptr) {
    *summary = "real-time: SCHED_FIFO priority " + std::to_string(o.priority) +
               ", memory locked" + (o.cpu >= 0 ? ", pinned to cpu " + std::to_string(o.cpu) : "");
  }
  return Status::Ok();
}

void LeaveRealtime(const RealtimePrevious& p) {
  if (!p.entered) return;
  sched_setscheduler(0, p.policy, &p.param);
  munlockall();
  sched_setaffinity(0, sizeof p.affinity, &p.affinity);
}

std::vector<ThreadScheduling> ProcessThreads() {
  std::vector<ThreadScheduling> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    ThreadScheduling t;
    t.tid = std::atoi(e.path().filename().c_str());
    if (t.tid <= 0) continue;
    std::ifstream comm(e.path() / "comm");
    std::getline(comm, t.name);
    // The thread may have ended since the directory was read: skipped.
    t.policy = sched_getscheduler(t.tid);
    sched_param sp{};
    if (t.policy < 0 || sched_getparam(t.tid, &sp) != 0) continue;
    t.priority = sp.sched_priority;
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<int> ThreadIds() {
  std::vector<int> ids;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const int tid = std::atoi(e.path().filename().c_str());
    if (tid > 0) ids.push_back(tid);
  }
  return ids;
}

Status CheckCycloneThreadsRealtime(const std::vector<int>& before, int* count) {
  // Cyclone DDS 0.10's thread names (ddsrt_thread_create names each one).
  static const char* const kNames[] = {"recv", "recvUC", "recvMC", "tev",       "dq.builtins",
                                       "dq.user", "gc", "lease",  "xmit.user", "fsm"};
  int n = 0;
  for (const ThreadScheduling& t : ProcessThreads()) {
    bool check = std::find(before.begin(), before.end(), t.tid) == before.end();
    for (const char* k : kNames) check |= t.name == k;
    if (!check) continue;
    ++n;
    if (t.policy != SCHED_FIFO) {
      if (count != nullptr) *count = n;
      return Status::Unsupported("Cyclone DDS thread '" + t.name + "' (tid " +
                                 std::to_string(t.tid) +
                                 ") is not SCHED_FIFO: its domain was created before real-time "
                                 "mode was entered");
    }
  }
  if (count != nullptr) *count = n;
  return Status::Ok();
}

namespace {

void* ProbeThread(void*) { return nullptr; }

// 0 if a thread can be started SCHED_FIFO at priority, else the error.
int ProbeFifoThread(int priority) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  sched_param param{};
  param.sched_priority = priority;
  int rc = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  if (rc == 0) rc = pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
  if (rc == 0) rc = pthread_attr_setschedparam(&attr, &param);
  pthread_t t;
  if (rc == 0) rc = pthread_create(&t, &attr, ProbeThread, nullptr);
  if (rc == 0) pthread_join(t, nullptr);
  pthread_attr_destroy(&attr);
  return rc;
}

}  // namespace

Status CheckConfigScheduling(const std::string& config_path) {
  std::ifstream in(config_path, std::ios::binary);
  if (!in) return Status::Ok();  // the domain's own error names a missing file
  std::string xml;
  constexpr size_t kMaxConfigBytes = size_t{1} << 20;
  xml.resize(kMaxConfigBytes);
  in.read(xml.data(), static_cast<std::streamsize>(xml.size()));
  xml.resize(static_cast<size_t>(in.gcount()));
  // Lower case, comments removed; then every <scheduling> block.
  std::string text;
  for (size_t i = 0; i < xml.size();) {
    if (xml.compare(i, 4, "<!--") == 0) {
      const size_t end = xml.find("-->", i + 4);
      if (end == std::string::npos) break;
      i = end + 3;
      continue;
    }
    text.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(xml[i++]))));
  }
  auto element = [](const std::string& block, const std::string& tag) -> std::string {
    const size_t open = block.find("<" + tag + ">");
    if (open == std::string::npos) return "";
    const size_t from = open + tag.size() + 2;
    const size_t close = block.find("</" + tag + ">", from);
    if (close == std::string::npos) return "";
    std::string v = block.substr(from, close - from);
    v.erase(0, v.find_first_not_of(" \t\r\n"));
    v.erase(v.find_last_not_of(" \t\r\n") + 1);
    return v;
  };
  for (size_t at = text.find("<scheduling>"); at != std::string::npos;
       at = text.find("<scheduling>", at + 1)) {
    const size_t end = text.find("</scheduling>", at);
    if (end == std::string::npos) break;
    const std::string block = text.substr(at, end - at);
    if (element(block, "class") != "realtime") continue;
    const std::string p = element(block, "priority");
    const bool numeric = !p.empty() && p.size() <= 3 &&
                         p.find_first_not_of("0123456789") == std::string::npos;
    const int priority = numeric ? std::atoi(p.c_str()) : sched_get_priority_min(SCHED_FIFO);
    const int rc = ProbeFifoThread(priority);
    if (rc != 0) {
      return Status::Unsupported(
          config_path + " schedules a Cyclone thread SCHED_FIFO at priority " +
          std::to_string(priority) + ", which this process may not (" + std::strerror(rc) +
          "; needs CAP_SYS_NICE or RLIMIT_RTPRIO >= " + std::to_string(priority) +
          ", ulimit -r): use it with the real-time mode's privilege, or a config without "
          "real-time scheduling (configs/dds-loopback.xml)");
    }
  }
  return Status::Ok();
}

}  // namespace ctab::dds
