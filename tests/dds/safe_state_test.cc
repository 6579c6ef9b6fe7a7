// The client's deadlines and safe state on loopback: a server that goes
// away (stopped in process, or its process killed) is reported lost within
// a few deadlines, queries then answer unknown (hold) without waiting, and
// answers resume by themselves when a server is back. Each test has its
// own domain id and the per-process discovery tag (test_tables.h).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/server.h"
#include "tests/dds/child_process.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr auto kDiscovery = 20s;  // generous: a loaded 2-core machine
// Short enough that a wait per query would show, long enough that a
// loaded machine answers a live server's query in time.
constexpr auto kDeadline = 200ms;
constexpr int kLostAfter = 3;

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

using testing::ChildProcess;

class SafeStateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    dds_.config_path = testing::LoopbackConfig();
    dir_ = fs::temp_directory_path() / ("ctab_dds_safe_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    table_ = (dir_ / "t.ctab").string();
    std::ofstream(table_, std::ios::binary) << testing::MakeTable({.variant = 0});
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<Server> StartServer() {
    ServerOptions o;
    o.cell = "test_cell";
    o.table_path = table_;
    o.dds = dds_;
    o.log = false;
    auto s = Server::Start(o);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(*s) : nullptr;
  }
  std::unique_ptr<Client> Connect(bool wait = true) {
    ClientOptions o;
    o.cell = "test_cell";
    o.dds = dds_;
    o.deadline = kDeadline;
    o.lost_after_misses = kLostAfter;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return nullptr;
    if (wait) {
      EXPECT_TRUE((*c)->WaitForService(kDiscovery).ok());
    }
    return std::move(*c);
  }
  // Queries until the client reports the service lost (at most 20
  // queries); returns how many it took, with their wall time in *seconds.
  int QueriesUntilLost(Client* c, double* seconds) {
    const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
    auto t0 = std::chrono::steady_clock::now();
    int n = 0;
    while (!c->service_lost() && n < 20) {
      auto r = c->Query(tcp, 2, nullptr);
      EXPECT_TRUE(r.ok());
      ++n;
    }
    *seconds = Seconds(std::chrono::steady_clock::now() - t0);
    return n;
  }
  // While lost: every query answers unknown at once. Returns the wall time
  // of `n` queries.
  double LostQueries(Client* c, int n) {
    const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      auto r = c->Query(tcp, 2, nullptr);
      EXPECT_TRUE(r.ok());
      if (r.ok()) {
        EXPECT_EQ(r->status, CTAB_DDS_UNKNOWN);
      }
    }
    return Seconds(std::chrono::steady_clock::now() - t0);
  }
  // Queries every 10 ms (up to 20 s) until one is answered by a server.
  bool AnswersResume(Client* c) {
    const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
    for (int i = 0; i < 2000; ++i) {
      auto r = c->Query(tcp, 2, nullptr);
      if (r.ok() && (r->status == CTAB_FREE || r->status == CTAB_COLLISION)) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }

  DdsOptions dds_;
  fs::path dir_;
  std::string table_;
};

TEST_F(SafeStateTest, StoppedServerLostAtOnceAndBack) {
  dds_.domain = 171;
  auto server = StartServer();
  ASSERT_TRUE(server);
  auto c = Connect();
  ASSERT_TRUE(c);
  const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  auto r = c->Query(tcp, 2, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->status == CTAB_FREE || r->status == CTAB_COLLISION) << r->status;
  EXPECT_FALSE(c->service_lost());

  server.reset();  // a clean stop: its reader and writer unmatch
  double s = 0;
  const int n = QueriesUntilLost(c.get(), &s);
  std::printf("stopped server: lost after %d queries, %.3f s\n", n, s);
  ASSERT_TRUE(c->service_lost());
  // Unmatched is known at once (the first query), a stall at the latest
  // after kLostAfter missed deadlines.
  EXPECT_LE(n, kLostAfter);
  EXPECT_EQ(c->lost_events(), 1u);
  // 100 queries while lost take far less than one deadline each.
  const double lost_s = LostQueries(c.get(), 100);
  std::printf("100 queries while lost: %.6f s\n", lost_s);
  EXPECT_LT(lost_s, 10 * Seconds(kDeadline));

  server = StartServer();
  ASSERT_TRUE(server);
  EXPECT_TRUE(AnswersResume(c.get()));
  EXPECT_FALSE(c->service_lost());
  EXPECT_GT(c->time_lost().count(), 0);
}

TEST_F(SafeStateTest, KilledServerProcessLostWithinDeadlines) {
  dds_.domain = 172;
  const std::vector<std::string> serve = {std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab",
                                          "serve", "--cell", "test_cell", "--table", table_,
                                          "--domain", "172", "--config", dds_.config_path};
  auto server = std::make_unique<ChildProcess>(serve, (dir_ / "serve1.log").string());
  ASSERT_TRUE(server->running());
  auto c = Connect();
  ASSERT_TRUE(c);
  ASSERT_TRUE(AnswersResume(c.get()));

  // SIGKILL: nothing tells the client; the server stays matched until its
  // lease expires, so only the missed deadlines can show it is gone.
  server->Kill();
  // Queries given no time (a cycle's budget already spent) answer unknown
  // but never waited: they are no missed deadlines.
  const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  for (int i = 0; i < 10; ++i) {
    auto r = c->Query(tcp, 2, nullptr, 0ns);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, CTAB_DDS_UNKNOWN);
  }
  EXPECT_FALSE(c->service_lost());
  EXPECT_EQ(c->deadline_misses(), 0u);
  double s = 0;
  const int n = QueriesUntilLost(c.get(), &s);
  std::printf("killed server: lost after %d queries, %.3f s (deadline %.3f s)\n", n, s,
              Seconds(kDeadline));
  ASSERT_TRUE(c->service_lost());
  EXPECT_LE(n, kLostAfter);
  EXPECT_LE(c->deadline_misses(), static_cast<uint64_t>(kLostAfter));
  const double lost_s = LostQueries(c.get(), 100);
  std::printf("100 queries while lost: %.6f s\n", lost_s);
  EXPECT_LT(lost_s, 10 * Seconds(kDeadline));

  server = std::make_unique<ChildProcess>(serve, (dir_ / "serve2.log").string());
  ASSERT_TRUE(server->running());
  EXPECT_TRUE(AnswersResume(c.get()));
  EXPECT_FALSE(c->service_lost());
}

TEST_F(SafeStateTest, NoServerAtStartAnswersUnknown) {
  dds_.domain = 173;
  auto c = Connect(/*wait=*/false);
  ASSERT_TRUE(c);
  EXPECT_FALSE(c->WaitForService(300ms).ok());
  EXPECT_TRUE(c->service_lost());
  EXPECT_LT(LostQueries(c.get(), 100), 10 * Seconds(kDeadline));
  EXPECT_EQ(c->deadline_misses(), 0u);  // it never waited
  auto server = StartServer();
  ASSERT_TRUE(server);
  EXPECT_TRUE(AnswersResume(c.get()));
}

TEST_F(SafeStateTest, CApiDeadlineLostAndUnknown) {
  dds_.domain = 174;
  auto server = StartServer();
  ASSERT_TRUE(server);
  ctab_dds_client* c = nullptr;
  ASSERT_EQ(ctab_dds_client_open("test_cell", dds_.domain, dds_.config_path.c_str(), &c), 0);
  EXPECT_EQ(ctab_dds_client_set_deadline(c, -1, 3), CTAB_DDS_E_ARG);
  EXPECT_EQ(ctab_dds_client_set_deadline(c, 200000, 0), CTAB_DDS_E_ARG);
  ASSERT_EQ(ctab_dds_client_set_deadline(c, 200000, 3), 0);
  ASSERT_EQ(ctab_dds_client_wait(c, 20000), 0);
  EXPECT_EQ(ctab_dds_client_lost(c), 0);
  double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  uint64_t pairs = 0, version = 0;
  int st = ctab_dds_query(c, tcp, 2, nullptr, -1, &pairs, &version);
  EXPECT_TRUE(st == CTAB_FREE || st == CTAB_COLLISION) << st;
  server.reset();
  st = ctab_dds_query(c, tcp, 2, nullptr, 5000, &pairs, &version);
  EXPECT_EQ(st, CTAB_DDS_UNKNOWN);
  EXPECT_EQ(ctab_dds_client_lost(c), 1);
  EXPECT_EQ(ctab_dds_query(c, tcp, 2, nullptr, -2, &pairs, &version), CTAB_DDS_E_ARG);
  ctab_dds_client_close(c);
}

}  // namespace
}  // namespace ctab::dds
