// The client's reply counts against a real `ctab serve`: every query of a
// normal run is answered (0 lost); replies held back by a stopped server
// (SIGSTOP) past their deadlines count late once it goes on (SIGCONT), not
// lost; queries sent to a server that is stopped and then killed are never
// answered and count lost, exactly as many as were sent to it. Counts
// only: the graces are far longer than any reply takes, so no timing is
// asserted.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/dds_env.h"
#include "tests/dds/child_process.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::ChildProcess;

constexpr auto kDiscovery = 20s;  // generous: a loaded 2-core machine
constexpr auto kGrace = 5s;       // for replies on their way at Settle
constexpr int kDomain = 191;

struct Served {
  fs::path dir;
  std::string table;
  std::unique_ptr<ChildProcess> server;
};

Served StartServer(const std::string& name) {
  Served s;
  s.dir = fs::temp_directory_path() /
          ("ctab_dds_reply_counts_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(s.dir);
  fs::create_directories(s.dir);
  s.table = (s.dir / "t.ctab").string();
  std::ofstream(s.table, std::ios::binary) << testing::MakeTable({.variant = 2});
  s.server = std::make_unique<ChildProcess>(
      std::vector<std::string>{std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab", "serve",
                               "--cell", "test_cell", "--table", s.table, "--domain",
                               std::to_string(kDomain), "--config", testing::LoopbackConfig(),
                               "--quiet"},
      (s.dir / "serve.log").string());
  return s;
}

// SIGSTOP, and true once the child is stopped (kill returns before it is).
bool StopServer(const ChildProcess& p) {
  int st = 0;
  return kill(p.pid(), SIGSTOP) == 0 && waitpid(p.pid(), &st, WUNTRACED) == p.pid() &&
         WIFSTOPPED(st);
}

std::unique_ptr<Client> ConnectClient() {
  ClientOptions co;
  co.cell = "test_cell";
  co.dds.domain = kDomain;
  co.dds.config_path = testing::LoopbackConfig();
  co.deadline = 5s;  // a normal query is answered, however loaded the machine
  co.log = false;
  auto c = Client::Connect(co);
  if (!c.ok()) return nullptr;
  if (!(*c)->WaitForService(kDiscovery).ok()) return nullptr;
  return std::move(*c);
}

TEST(ReplyCountsTest, NormalRunLosesNone) {
  testing::UseProcessTag();
  Served s = StartServer("normal");
  ASSERT_TRUE(s.server->running());
  auto c = ConnectClient();
  ASSERT_NE(c, nullptr);
  uint64_t rng = 7;
  for (int i = 0; i < 500; ++i) {
    std::vector<double> tcp = testing::RandomTcp(2, &rng);
    auto r = c->Query(tcp.data(), 2, nullptr);
    ASSERT_TRUE(r.ok());
  }
  // Pipelined queries left in flight at the end: Settle gives them up and
  // waits for their replies.
  for (int i = 0; i < 20; ++i) {
    std::vector<double> tcp = testing::RandomTcp(2, &rng);
    ASSERT_TRUE(c->Send(tcp.data(), 2, nullptr).ok());
  }
  auto n = c->Settle(kGrace);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->sent, 520u);  // the probes of WaitForService are not queries
  EXPECT_EQ(n->on_time + n->late, 520u);
  EXPECT_EQ(n->unanswered, 0u);
  EXPECT_EQ(c->in_flight(), 0);
}

TEST(ReplyCountsTest, HeldBackRepliesCountLateNotLost) {
  testing::UseProcessTag();
  Served s = StartServer("late");
  ASSERT_TRUE(s.server->running());
  auto c = ConnectClient();
  ASSERT_NE(c, nullptr);
  uint64_t rng = 8;
  std::vector<double> tcp = testing::RandomTcp(2, &rng);
  ASSERT_TRUE(c->Query(tcp.data(), 2, nullptr).ok());
  ASSERT_TRUE(StopServer(*s.server));
  // A stopped server cannot answer: each query answers unknown.
  constexpr int kHeld = 10;
  for (int i = 0; i < kHeld; ++i) {
    auto r = c->Query(tcp.data(), 2, nullptr, 2ms);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, CTAB_DDS_UNKNOWN);
  }
  ASSERT_EQ(kill(s.server->pid(), SIGCONT), 0);
  auto n = c->Settle(kGrace);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->sent, 1u + kHeld);
  EXPECT_EQ(n->on_time, 1u);
  EXPECT_EQ(n->late, static_cast<uint64_t>(kHeld));
  EXPECT_EQ(n->unanswered, 0u);
}

// A client that gives up its queries goes on sending: a server that falls
// behind owes it more replies than kMaxInFlight, and answers them in one
// burst once it catches up. Every one must arrive (the reply history holds
// kReplyDepth per client); with a history of kMaxInFlight the oldest were
// dropped and counted lost.
TEST(ReplyCountsTest, ABacklogBeyondThePipelineArrivesLate) {
  testing::UseProcessTag();
  Served s = StartServer("backlog");
  ASSERT_TRUE(s.server->running());
  auto c = ConnectClient();
  ASSERT_NE(c, nullptr);
  uint64_t rng = 11;
  std::vector<double> tcp = testing::RandomTcp(2, &rng);
  ASSERT_TRUE(StopServer(*s.server));
  constexpr int kOwed = 3 * kMaxInFlight;
  static_assert(kOwed < kReplyDepth && kOwed < kQueryReaderDepth);
  for (int i = 0; i < kOwed; ++i) {
    auto r = c->Query(tcp.data(), 2, nullptr, 0ms);  // given up at once
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r->status, CTAB_DDS_UNKNOWN);
  }
  ASSERT_EQ(kill(s.server->pid(), SIGCONT), 0);
  auto n = c->Settle(kGrace);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->sent, static_cast<uint64_t>(kOwed));
  EXPECT_EQ(n->late, static_cast<uint64_t>(kOwed));
  EXPECT_EQ(n->unanswered, 0u);
}

TEST(ReplyCountsTest, QueriesToAKilledServerCountLost) {
  testing::UseProcessTag();
  Served s = StartServer("killed");
  ASSERT_TRUE(s.server->running());
  auto c = ConnectClient();
  ASSERT_NE(c, nullptr);
  uint64_t rng = 9;
  std::vector<double> tcp = testing::RandomTcp(2, &rng);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(c->Query(tcp.data(), 2, nullptr).ok());
  // Stopped, the server takes nothing more; killed, it never answers.
  ASSERT_TRUE(StopServer(*s.server));
  constexpr int kLost = 8;
  for (int i = 0; i < kLost / 2; ++i) {
    ASSERT_TRUE(c->Query(tcp.data(), 2, nullptr, 1ms).ok());
  }
  for (int i = 0; i < kLost / 2; ++i) ASSERT_TRUE(c->Send(tcp.data(), 2, nullptr).ok());
  s.server->Kill();
  auto n = c->Settle(500ms);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->sent, 5u + kLost);
  EXPECT_EQ(n->on_time, 5u);
  EXPECT_EQ(n->late, 0u);
  EXPECT_EQ(n->unanswered, static_cast<uint64_t>(kLost));
}

TEST(ReplyCountsTest, TheCApiCountsAndSettles) {
  testing::UseProcessTag();
  Served s = StartServer("c_api");
  ASSERT_TRUE(s.server->running());
  ctab_dds_client* c = nullptr;
  ASSERT_EQ(ctab_dds_client_open("test_cell", kDomain, testing::LoopbackConfig().c_str(), &c), 0);
  ASSERT_EQ(ctab_dds_client_wait(c, 20000), 0);
  uint64_t rng = 10;
  std::vector<double> tcp = testing::RandomTcp(2, &rng);
  for (int i = 0; i < 50; ++i) {
    const int rc = ctab_dds_query(c, tcp.data(), 2, nullptr, 5000, nullptr, nullptr);
    ASSERT_TRUE(rc == CTAB_FREE || rc == CTAB_COLLISION) << rc;
  }
  ctab_dds_reply_counts n{};
  ASSERT_EQ(ctab_dds_client_reply_counts(c, &n), 0);
  EXPECT_EQ(n.sent, 50u);
  EXPECT_EQ(n.on_time, 50u);
  ASSERT_TRUE(StopServer(*s.server));
  EXPECT_EQ(ctab_dds_query(c, tcp.data(), 2, nullptr, 0, nullptr, nullptr), CTAB_DDS_UNKNOWN);
  s.server->Kill();
  ASSERT_EQ(ctab_dds_client_settle(c, 200, &n), 0);
  EXPECT_EQ(n.sent, 51u);
  EXPECT_EQ(n.on_time, 50u);
  EXPECT_EQ(n.late, 0u);
  EXPECT_EQ(n.unanswered, 1u);
  EXPECT_EQ(ctab_dds_client_settle(c, -1, &n), CTAB_DDS_E_ARG);
  EXPECT_EQ(ctab_dds_client_reply_counts(nullptr, &n), CTAB_DDS_E_ARG);
  ctab_dds_client_close(c);
}

}  // namespace
}  // namespace ctab::dds
