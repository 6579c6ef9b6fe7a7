// Redundant servers: two `ctab serve` processes for one cell; the client
// takes the first valid reply of each query. One server is killed
// (SIGKILL) under a 1 kHz query loop: every cycle still gets an answer
// within its deadline and every answer is the in-process table's. With one
// server the same kill costs every query after it (the dead server stays
// matched for its lease), which is what the redundancy is for.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "tests/dds/child_process.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::ChildProcess;

constexpr auto kDiscovery = 20s;  // generous: a loaded 2-core machine
// The test's deadline: far above a loopback round trip, so that on a busy
// shared machine only a missing server can miss it (the figures at a 1 ms
// cycle budget are ci/chaos's and docs/benchmarks.md's). With one server
// killed and no second one every later query would miss it.
constexpr auto kDeadline = 50ms;
constexpr int kCyclesBefore = 1000, kCyclesAfter = 2000;

TEST(RedundantServersTest, KillOneOfTwoUnderLoad) {
  testing::UseProcessTag();
  const fs::path dir = fs::temp_directory_path() / ("ctab_dds_redundant_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string table = (dir / "t.ctab").string();
  const std::string bytes = testing::MakeTable({.variant = 2});
  std::ofstream(table, std::ios::binary) << bytes;
  ctab_table* ref = nullptr;
  ASSERT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &ref), 0);

  DdsOptions dds;
  dds.domain = 186;
  dds.config_path = testing::LoopbackConfig();
  const std::vector<std::string> serve = {std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab",
                                          "serve", "--cell", "test_cell", "--table", table,
                                          "--domain", "186", "--config", dds.config_path,
                                          "--quiet"};
  ChildProcess a(serve, (dir / "a.log").string());
  ChildProcess b(serve, (dir / "b.log").string());
  ASSERT_TRUE(a.running() && b.running());

  ClientOptions co;
  co.cell = "test_cell";
  co.dds = dds;
  co.deadline = kDeadline;
  auto client = Client::Connect(co);
  ASSERT_TRUE(client.ok());
  Client& c = **client;
  ASSERT_TRUE(c.WaitForService(kDiscovery).ok());
  uint64_t rng = 12345;
  // Both servers answer: the second reply to a query is a duplicate.
  const auto until = std::chrono::steady_clock::now() + kDiscovery;
  while (c.late() == 0 && std::chrono::steady_clock::now() < until) {
    std::vector<double> tcp = testing::RandomTcp(2, &rng);
    ASSERT_TRUE(c.Query(tcp.data(), 2, nullptr).ok());
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_GT(c.late(), 0u) << "the second server never answered";

  int unanswered = 0, wrong = 0, over_1ms = 0, answered = 0;
  std::vector<int64_t> rtt;
  auto next = std::chrono::steady_clock::now();
  for (int cycle = 0; cycle < kCyclesBefore + kCyclesAfter; ++cycle) {
    if (cycle == kCyclesBefore) a.Kill();
    next += 1ms;
    std::this_thread::sleep_until(next);
    std::vector<double> tcp = testing::RandomTcp(2, &rng);
    auto r = c.Query(tcp.data(), 2, nullptr);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (r->status == CTAB_DDS_UNKNOWN) {
      ++unanswered;
      continue;
    }
    ++answered;
    uint64_t pairs = 0;
    const int want = ctab_query(ref, tcp.data(), &pairs);
    if (r->status != want || (want == CTAB_COLLISION && r->pairs != pairs) ||
        r->table_hash != ctab_content_hash(ref)) {
      ++wrong;
    }
    rtt.push_back(r->receive_ns - r->send_ns);
    if (r->receive_ns - r->send_ns > 1000000) ++over_1ms;
  }
  std::sort(rtt.begin(), rtt.end());
  std::printf("%d cycles at 1 kHz, one of two servers killed after %d: %d answered, %d unanswered "
              "within %lld ms, %d wrong, %d answers later than 1 ms, p50 %.1f us, max %.1f us, "
              "lost %llu times\n",
              kCyclesBefore + kCyclesAfter, kCyclesBefore, answered, unanswered,
              static_cast<long long>(kDeadline / 1ms), wrong, over_1ms,
              rtt.empty() ? 0.0 : rtt[rtt.size() / 2] / 1000.0,
              rtt.empty() ? 0.0 : rtt.back() / 1000.0,
              static_cast<unsigned long long>(c.lost_events()));
  EXPECT_EQ(unanswered, 0);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(c.lost_events(), 0u);
  EXPECT_EQ(c.misrouted(), 0u);
  ctab_close(ref);
  b.Kill();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ctab::dds
