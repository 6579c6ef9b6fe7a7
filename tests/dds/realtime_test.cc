// The real-time mode (`ctab serve --realtime`): with the privilege every
// thread started afterwards runs SCHED_FIFO at the priority, pinned and
// with memory locked; without it EnterRealtime fails, names what it needs
// and leaves the process as it was. Each case runs in a forked child (the
// policy and the capabilities are per process).
#include "runtime/dds/realtime.h"

#include <gtest/gtest.h>
#include <linux/capability.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <thread>

namespace ctab::dds {
namespace {

// Runs body in a child; its exit status (0 = all good), or -1.
template <typename F>
int InChild(F body) {
  pid_t pid = ::fork();
  if (pid == 0) ::_exit(body());
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Drops CAP_SYS_NICE and CAP_IPC_LOCK from this process (effective and
// permitted) and sets RLIMIT_RTPRIO and RLIMIT_MEMLOCK to 0: the position of
// an unprivileged service account.
bool DropPrivilege() {
  __user_cap_header_struct hdr{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2] = {};
  if (syscall(SYS_capget, &hdr, data) != 0) return false;
  for (int cap : {CAP_SYS_NICE, CAP_IPC_LOCK}) {
    data[cap / 32].effective &= ~(1u << (cap % 32));
    data[cap / 32].permitted &= ~(1u << (cap % 32));
  }
  if (syscall(SYS_capset, &hdr, data) != 0) return false;
  rlimit zero{0, 0};
  return setrlimit(RLIMIT_RTPRIO, &zero) == 0 && setrlimit(RLIMIT_MEMLOCK, &zero) == 0;
}

TEST(RealtimeTest, WithoutPrivilegeFailsClearlyAndChangesNothing) {
  const int rc = InChild([] {
    if (!DropPrivilege()) return 10;
    cpu_set_t before;
    sched_getaffinity(0, sizeof before, &before);
    std::string summary;
    Status s = EnterRealtime({.priority = 80, .cpu = 0}, &summary);
    if (s.ok()) return 11;
    const std::string m = s.message();
    std::fprintf(stderr, "without privilege: %s\n", m.c_str());
    if (m.find("needs CAP_") == std::string::npos) return 12;
    if (sched_getscheduler(0) != SCHED_OTHER) return 13;
    cpu_set_t after;
    sched_getaffinity(0, sizeof after, &after);
    if (!CPU_EQUAL(&before, &after)) return 14;
    return 0;
  });
  EXPECT_EQ(rc, 0) << "10 cannot drop privilege, 11 succeeded anyway, 12 reason does not say "
                      "what is needed, 13 policy changed, 14 affinity changed";
}

TEST(RealtimeTest, WithPrivilegeLaterThreadsInheritIt) {
  const int rc = InChild([] {
    std::string summary;
    Status s = EnterRealtime({.priority = 10, .cpu = 0}, &summary);
    if (!s.ok()) {
      std::fprintf(stderr, "no privilege here: %s\n", s.message().c_str());
      return 77;
    }
    int policy = -1, cpu = -1, ok = 0;
    sched_param sp{};
    std::thread t([&] {
      pthread_getschedparam(pthread_self(), &policy, &sp);
      cpu = sched_getcpu();
      cpu_set_t set;
      sched_getaffinity(0, sizeof set, &set);
      ok = CPU_COUNT(&set) == 1 && CPU_ISSET(0, &set);
    });
    t.join();
    if (policy != SCHED_FIFO || sp.sched_priority != 10) return 20;
    if (!ok || cpu != 0) return 21;
    if (summary.find("SCHED_FIFO priority 10") == std::string::npos) return 22;
    return 0;
  });
  if (rc == 77) GTEST_SKIP() << "no CAP_SYS_NICE / CAP_IPC_LOCK here";
  EXPECT_EQ(rc, 0) << "20 thread not SCHED_FIFO 10, 21 not pinned, 22 summary";
}

TEST(RealtimeTest, RefusesBadArguments) {
  EXPECT_FALSE(EnterRealtime({.priority = 0}, nullptr).ok());
  EXPECT_FALSE(EnterRealtime({.priority = 100}, nullptr).ok());
  EXPECT_FALSE(EnterRealtime({.priority = 10, .cpu = 100000}, nullptr).ok());
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
}

}  // namespace
}  // namespace ctab::dds
