// The real-time mode (`ctab serve --realtime`, ClientOptions::realtime):
// with the privilege every thread started afterwards runs SCHED_FIFO at the
// priority, pinned and with memory locked; without it EnterRealtime fails,
// names what it needs and leaves the process as it was. A Client in
// real-time mode has Cyclone's threads real-time (inherited, or the recv
// thread as configs/dds-realtime.xml says) and refuses a domain whose
// threads are not. Each case runs in a forked child (the policy and the
// capabilities are per process).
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

#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "tests/dds/test_tables.h"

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

// The Cyclone threads of this process: how many, how many of them run
// SCHED_FIFO at priority, and whether each is pinned to CPU 0 alone.
struct CycloneThreads {
  int count = 0, at_priority = 0, pinned = 0;
  int recv_priority = -1;  // "recv", -1 if absent
  bool recv_uc = false;    // a "recvUC" thread exists
};
CycloneThreads Cyclone(int priority) {
  CycloneThreads c;
  for (const ThreadScheduling& t : ProcessThreads()) {
    if (t.name != "recv" && t.name != "recvUC" && t.name != "tev" && t.name != "dq.builtins" &&
        t.name != "gc" && t.name != "lease") {
      continue;
    }
    ++c.count;
    if (t.name == "recv") c.recv_priority = t.policy == SCHED_FIFO ? t.priority : 0;
    if (t.name == "recvUC") c.recv_uc = true;
    if (t.policy == SCHED_FIFO && t.priority == priority) ++c.at_priority;
    cpu_set_t set;
    if (sched_getaffinity(t.tid, sizeof set, &set) == 0 && CPU_COUNT(&set) == 1 &&
        CPU_ISSET(0, &set)) {
      ++c.pinned;
    }
  }
  return c;
}

ClientOptions RealtimeClient(int domain, const std::string& config, int priority) {
  ClientOptions o;
  o.cell = "rt_cell";
  o.dds = {domain, config};
  o.log = false;
  o.realtime = RealtimeOptions{.priority = priority, .cpu = 0};
  return o;
}

TEST(RealtimeTest, ClientWithoutPrivilegeIsRefusedAndChangesNothing) {
  testing::UseProcessTag();
  const std::string config = testing::LoopbackConfig();
  const int rc = InChild([&] {
    if (!DropPrivilege()) return 10;
    cpu_set_t before;
    sched_getaffinity(0, sizeof before, &before);
    auto c = Client::Connect(RealtimeClient(188, config, 80));
    if (c.ok()) return 11;
    std::fprintf(stderr, "client without privilege: %s\n", c.status().message().c_str());
    if (c.status().code() != StatusCode::kUnsupported) return 12;
    if (c.status().message().find("real-time mode refused") == std::string::npos ||
        c.status().message().find("needs CAP_") == std::string::npos) {
      return 13;
    }
    if (sched_getscheduler(0) != SCHED_OTHER) return 14;
    cpu_set_t after;
    sched_getaffinity(0, sizeof after, &after);
    if (!CPU_EQUAL(&before, &after)) return 15;
    if (Cyclone(80).count != 0) return 16;  // refused before DDS started
    // The C API: its own code and the reason.
    ctab_dds_client* cc = nullptr;
    char why[256] = "unset";
    if (ctab_dds_client_open_realtime("rt_cell", 188, config.c_str(), 80, 0, &cc, why,
                                      sizeof why) != CTAB_DDS_E_REALTIME) {
      return 17;
    }
    if (cc != nullptr || std::strstr(why, "needs CAP_") == nullptr) return 18;
    if (sched_getscheduler(0) != SCHED_OTHER) return 19;
    return 0;
  });
  EXPECT_EQ(rc, 0) << "10 cannot drop privilege, 11 connected anyway, 12 not kUnsupported, 13 "
                      "reason, 14 policy changed, 15 affinity changed, 16 DDS started, 17 C code, "
                      "18 C reason, 19 C policy changed";
}

TEST(RealtimeTest, ClientCycloneThreadsInheritTheMode) {
  testing::UseProcessTag();
  const std::string config = testing::LoopbackConfig();
  const int rc = InChild([&] {
    auto c = Client::Connect(RealtimeClient(189, config, 10));
    if (!c.ok()) {
      std::fprintf(stderr, "no real-time client here: %s\n", c.status().message().c_str());
      return c.status().code() == StatusCode::kUnsupported ? 77 : 20;
    }
    if (sched_getscheduler(0) != SCHED_FIFO) return 21;
    // Cyclone names its threads once they run: wait for the names.
    CycloneThreads t;
    for (int i = 0; i < 200 && (t = Cyclone(10)).count < 4; ++i) ::usleep(10000);
    std::fprintf(stderr, "%s: %d Cyclone threads, %d at FIFO 10, %d pinned\n",
                 (*c)->realtime_summary().c_str(), t.count, t.at_priority, t.pinned);
    if (t.count < 4) return 22;  // recv, tev, gc, lease at least
    if (t.at_priority != t.count) return 23;
    if (t.pinned != t.count) return 24;
    if ((*c)->realtime_summary().find("Cyclone threads SCHED_FIFO") == std::string::npos ||
        (*c)->realtime_summary().find("; 0 Cyclone") != std::string::npos) {
      return 25;  // none checked
    }
    return 0;
  });
  if (rc == 77) GTEST_SKIP() << "no CAP_SYS_NICE / CAP_IPC_LOCK here";
  EXPECT_EQ(rc, 0) << "20 connect failed, 21 calling thread not FIFO, 22 too few Cyclone threads, "
                      "23 one not FIFO 10, 24 one not pinned, 25 summary";
}

TEST(RealtimeTest, RealtimeConfigSchedulesTheReceiveThread) {
  testing::UseProcessTag();
  const std::string config =
      std::string(CTAB_SOURCE_DIR) + "/configs/dds-realtime.xml";
  const int rc = InChild([&] {
    auto c = Client::Connect(RealtimeClient(190, config, 10));
    if (!c.ok()) {
      std::fprintf(stderr, "no real-time client here: %s\n", c.status().message().c_str());
      return c.status().code() == StatusCode::kUnsupported ? 77 : 30;
    }
    CycloneThreads t;
    for (int i = 0; i < 200 && (t = Cyclone(10)).count < 4; ++i) ::usleep(10000);
    if (t.recv_priority != 85) return 31;  // as the XML says, not inherited
    if (t.recv_uc) return 32;              // one receive thread
    if (t.at_priority != t.count - 1) return 33;  // the others inherit 10
    if (t.pinned != t.count) return 34;
    return 0;
  });
  if (rc == 77) GTEST_SKIP() << "no CAP_SYS_NICE / CAP_IPC_LOCK here";
  EXPECT_EQ(rc, 0) << "30 connect failed, 31 recv not FIFO 85, 32 a recvUC thread, 33 others "
                      "not FIFO 10, 34 not pinned";
}

// Cyclone aborts a process that may not create a thread its config
// schedules SCHED_FIFO; the domain is refused before that, with the reason.
TEST(RealtimeTest, RealtimeConfigWithoutPrivilegeIsRefusedNotAborted) {
  testing::UseProcessTag();
  const std::string config = std::string(CTAB_SOURCE_DIR) + "/configs/dds-realtime.xml";
  const int rc = InChild([&] {
    if (!DropPrivilege()) return 40;
    ClientOptions o = RealtimeClient(191, config, 10);
    o.realtime.reset();  // a plain client, only its config asks for SCHED_FIFO
    auto c = Client::Connect(o);
    if (c.ok()) return 41;
    std::fprintf(stderr, "real-time config without privilege: %s\n",
                 c.status().message().c_str());
    if (c.status().code() != StatusCode::kUnsupported) return 42;
    if (c.status().message().find("SCHED_FIFO at priority 85") == std::string::npos) return 43;
    return 0;
  });
  EXPECT_EQ(rc, 0) << "-1 aborted (Cyclone's own failure), 40 cannot drop privilege, 41 "
                      "connected anyway, 42 another code, 43 reason does not name the priority";
  // With the privilege the same config passes the check (the probe thread
  // starts), so the check is not a blanket refusal.
  const int ok = InChild([&] {
    if (CheckConfigScheduling(config).ok()) return 0;
    std::string summary;
    return EnterRealtime({.priority = 85, .cpu = -1}, &summary).ok() ? 1 : 77;
  });
  if (ok == 77) GTEST_SKIP() << "no CAP_SYS_NICE here: the privileged half cannot run";
  EXPECT_EQ(ok, 0) << "refused although this process may schedule SCHED_FIFO 85";
}

TEST(RealtimeTest, ClientRefusesADomainStartedWithoutTheMode) {
  testing::UseProcessTag();
  const std::string config = testing::LoopbackConfig();
  const int rc = InChild([&] {
    ClientOptions plain = RealtimeClient(191, config, 10);
    plain.realtime.reset();
    auto first = Client::Connect(plain);  // Cyclone's threads start SCHED_OTHER
    if (!first.ok()) return 40;
    auto c = Client::Connect(RealtimeClient(191, config, 10));
    if (c.ok()) {
      // Without the privilege the refusal is another one: not this case.
      return 41;
    }
    std::fprintf(stderr, "second client: %s\n", c.status().message().c_str());
    if (c.status().message().find("needs CAP_") != std::string::npos) return 77;
    if (c.status().code() != StatusCode::kUnsupported ||
        c.status().message().find("created before real-time mode") == std::string::npos) {
      return 42;
    }
    if (sched_getscheduler(0) != SCHED_OTHER) return 43;  // given back
    return 0;
  });
  if (rc == 77) GTEST_SKIP() << "no CAP_SYS_NICE / CAP_IPC_LOCK here";
  EXPECT_EQ(rc, 0) << "40 plain connect failed, 41 connected in real-time mode, 42 reason, 43 "
                      "thread left real-time";
}

TEST(RealtimeTest, ClientRefusesASharedParticipant) {
  ClientOptions o;
  o.cell = "rt_cell";
  o.participant = 12345;  // never used: refused before
  o.realtime = RealtimeOptions{};
  auto c = Client::Connect(o);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument) << c.status().message();
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
}

}  // namespace
}  // namespace ctab::dds
