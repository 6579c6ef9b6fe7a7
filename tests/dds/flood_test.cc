// Floods against `ctab serve` (a process, so its memory can be read from
// /proc) on configs/dds-loopback.xml: 50000 distinct client ids leave the
// server's memory bounded and a victim's queries answered; a query flood
// from one participant is rate-limited while another client keeps being
// answered. The attackers are dds_intruder processes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/status_watcher.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Bin;
using testing::ChildProcess;
using testing::ReadFile;
using testing::StatusWatcher;

// Resident set of a process, bytes (VmRSS in /proc/PID/status); 0 if unknown.
uint64_t RssBytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  }
  return 0;
}

class FloodTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    static const std::map<std::string, int> kDomains = {
        {"ClientIdFloodLeavesServerMemoryBounded", 214},
        {"QueryFloodIsRateLimitedPerParticipant", 215},
        {"OversizedSampleDroppedBeforeReassembly", 219},
    };
    const int domain = testing::TestDomain(kDomains);
    ASSERT_GE(domain, 0);
    dds_ = {domain, testing::LoopbackConfig()};
    dir_ = testing::ScratchDir("ctab_dds_flood");
    table_ = (dir_ / "t.ctab").string();
    bytes_ = testing::MakeTable({.variant = 0});
    std::ofstream(table_, std::ios::binary) << bytes_;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<ChildProcess> Serve(std::vector<std::string> extra,
                                      std::vector<std::string> env = {}) {
    std::vector<std::string> a = {Bin("runtime/tools/ctab"), "serve", "--cell", "test_cell",
                                  "--table", table_, "--domain", std::to_string(dds_.domain),
                                  "--config", dds_.config_path};
    a.insert(a.end(), extra.begin(), extra.end());
    return std::make_unique<ChildProcess>(a, (dir_ / "serve.log").string(), env);
  }
  std::unique_ptr<ChildProcess> Intruder(const std::vector<std::string>& args) {
    std::vector<std::string> a = {Bin("tests/dds/dds_intruder"), std::to_string(dds_.domain),
                                  dds_.config_path, "test_cell"};
    a.insert(a.end(), args.begin(), args.end());
    return std::make_unique<ChildProcess>(a, (dir_ / "intruder.log").string());
  }
  std::unique_ptr<Client> Connect() {
    ClientOptions o;
    o.cell = "test_cell";
    o.dds = dds_;
    o.log = false;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok() || !(*c)->WaitForService(20s).ok()) return nullptr;
    return std::move(*c);
  }

  // The victim: a query every `period` until stop, each compared with the
  // table in process. Counts answered / unknown / wrong.
  struct Victim {
    std::atomic<bool> stop{false};
    std::atomic<int> answered{0}, unknown{0}, wrong{0};
  };
  void RunVictim(Client* c, Victim* v, std::chrono::milliseconds period,
                 std::chrono::milliseconds deadline) {
    ctab_table* ref = nullptr;
    ASSERT_EQ(ctab_open_memory(bytes_.data(), bytes_.size(), &ref), 0);
    uint64_t seed = 3;
    while (!v->stop.load()) {
      std::vector<double> tcp = testing::RandomTcp(2, &seed);
      auto r = c->Query(tcp.data(), 2, nullptr, deadline);
      uint64_t pairs = 0;
      const int want = ctab_query(ref, tcp.data(), &pairs);
      if (!r.ok() || r->status == CTAB_DDS_UNKNOWN) {
        ++v->unknown;
      } else if (r->status != want || (want == CTAB_COLLISION && r->pairs != pairs)) {
        ++v->wrong;
      } else {
        ++v->answered;
      }
      std::this_thread::sleep_for(period);
    }
    ctab_close(ref);
  }

  DdsOptions dds_;
  fs::path dir_;
  std::string table_, bytes_;
};

TEST_F(FloodTest, ClientIdFloodLeavesServerMemoryBounded) {
  // A short idle time, so the test also sees idle clients unregistered.
  auto server = Serve({"--client-idle-ms", "2000"});
  auto client = Connect();
  ASSERT_TRUE(client) << ReadFile(dir_ / "serve.log");
  for (int i = 0; i < 200; ++i) (void)client->Query(std::vector<double>(6, 0).data(), 2, nullptr);
  const uint64_t rss0 = RssBytes(server->pid());
  ASSERT_GT(rss0, 0u);

  Victim v;
  std::thread victim([&] { RunVictim(client.get(), &v, 2ms, 500ms); });
  auto flood = Intruder({"flood-ids", "50000"});
  EXPECT_EQ(flood->Wait(), 0) << ReadFile(dir_ / "intruder.log");
  std::this_thread::sleep_for(1s);  // the server drains what is queued
  v.stop = true;
  victim.join();
  const uint64_t rss1 = RssBytes(server->pid());

  // A status published after the drain: one from during the flood (a
  // second a status) counts only the refusals made by then.
  const int64_t drained = RealtimeNs();
  StatusWatcher status(dds_);
  ctab_dds_ServerStatus s;
  ASSERT_TRUE(status.WaitNewer(&s, drained, 10s));
  std::printf("server RSS %.1f MB before, %.1f MB after 50000 client ids; registered %llu, "
              "released %llu, refused %llu; victim %d answered, %d unknown\n",
              rss0 / 1e6, rss1 / 1e6, static_cast<unsigned long long>(s.clients),
              static_cast<unsigned long long>(s.clients_released),
              static_cast<unsigned long long>(s.queries_refused), v.answered.load(),
              v.unknown.load());
  // Bounded: at most 256 instances of the flooder (per-participant cap)
  // and the victim's; most ids were refused (100 new ids a second per
  // participant). Unbounded, 50000 instances with their histories take
  // well over 100 MB (docs/benchmarks.md).
  EXPECT_LE(s.clients, 256u + 1u);
  // The flood reached the server, and nearly every new id was refused
  // rather than registered. Not all 50000: beside a parallel ctest the
  // server's reader (KEEP_LAST 4096) overflows and drops samples before
  // they are counted (31,080 and 38,927 refusals seen so, about 49,800 on
  // a quiet machine).
  EXPECT_GE(s.queries_refused, 20000u);
  EXPECT_GE(s.queries_refused, 10 * (s.clients + s.clients_released));
  EXPECT_LT(rss1, rss0 + (48u << 20)) << "RSS " << rss0 << " -> " << rss1;
  // The victim was answered, correctly.
  EXPECT_EQ(v.wrong.load(), 0);
  EXPECT_GT(v.answered.load(), 0);
  EXPECT_LE(v.unknown.load(), v.answered.load() / 20) << "victim starved";

  // Idle clients go: after 2 s without queries only the clients still
  // heard remain (none: the victim stopped too).
  std::this_thread::sleep_for(3500ms);
  ASSERT_TRUE(status.WaitNewer(&s, RealtimeNs(), 5s));
  EXPECT_EQ(s.clients, 0u);
  EXPECT_EQ(server->Terminate(), 0);
}

TEST_F(FloodTest, QueryFloodIsRateLimitedPerParticipant) {
  constexpr int kRate = 2000;  // per participant per second (burst 200)
  auto server = Serve({"--max-query-rate", std::to_string(kRate)});
  auto client = Connect();
  ASSERT_TRUE(client) << ReadFile(dir_ / "serve.log");

  Victim v;
  std::thread victim([&] { RunVictim(client.get(), &v, 2ms, 500ms); });
  std::this_thread::sleep_for(300ms);
  const auto wall0 = std::chrono::steady_clock::now();
  auto flood = Intruder({"flood", "3"});
  EXPECT_EQ(flood->Wait(), 0) << ReadFile(dir_ / "intruder.log");
  const double flood_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::this_thread::sleep_for(1s);  // the server drains what is queued
  v.stop = true;
  victim.join();

  // A status published after the drain (as in the client-id flood), not
  // whichever one the watcher hears first.
  const int64_t drained = RealtimeNs();
  StatusWatcher status(dds_);
  ctab_dds_ServerStatus s;
  ASSERT_TRUE(status.WaitNewer(&s, drained, 10s));
  const std::string wrote = ReadFile(dir_ / "intruder.log");
  std::printf("%s refused %llu, answered %llu in %.1f s; victim %d answered, %d unknown\n",
              wrote.c_str(), static_cast<unsigned long long>(s.queries_refused),
              static_cast<unsigned long long>(s.queries), flood_s, v.answered.load(),
              v.unknown.load());
  // The flooder got at most its rate (plus a burst) over the whole run...
  const double victim_queries = v.answered.load() + v.unknown.load() + 1000;
  EXPECT_LE(static_cast<double>(s.queries),
            victim_queries + kRate * (flood_s + 1.5) + kRate / 10.0);
  EXPECT_GT(s.queries_refused, 1000u);
  // ...and the victim kept being answered, correctly.
  EXPECT_EQ(v.wrong.load(), 0);
  EXPECT_GT(v.answered.load(), 0);
  EXPECT_LE(v.unknown.load(), v.answered.load() / 20) << "victim starved";
  EXPECT_EQ(server->Terminate(), 0);
}

// The configs' MaxSampleSize (CTAB_DDS_MAX_SAMPLE_SIZE here 1 MiB for the
// server only): a 2 MiB version is dropped by DDS on receipt, before it is
// reassembled, and the server never sees it (were it seen, it would be
// refused as another model: a 2 MiB test table needs a finer grid); a
// small one still goes live.
TEST_F(FloodTest, OversizedSampleDroppedBeforeReassembly) {
  auto server = Serve({}, {"CTAB_DDS_MAX_SAMPLE_SIZE=1MiB"});
  auto client = Connect();
  ASSERT_TRUE(client) << ReadFile(dir_ / "serve.log");
  const std::string big = (dir_ / "big.ctab").string(), small = (dir_ / "small.ctab").string();
  const std::string big_bytes = testing::MakeTable({.variant = 1, .grid_cells = 16, .fill_codes = 240000});
  ASSERT_GT(big_bytes.size(), 2u << 20);
  std::ofstream(big, std::ios::binary) << big_bytes;
  std::ofstream(small, std::ios::binary) << testing::MakeTable({.variant = 1});
  const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  auto live = [&] {
    auto r = client->Query(tcp, 2, nullptr, 1s);
    return r.ok() && r->status >= 0 ? r->table_version : ~uint64_t{0};
  };
  EXPECT_EQ(Intruder({"publish", big, "5", "3"})->Wait(), 0) << ReadFile(dir_ / "intruder.log");
  EXPECT_EQ(live(), 0u);
  EXPECT_EQ(Intruder({"publish", small, "6", "2"})->Wait(), 0) << ReadFile(dir_ / "intruder.log");
  uint64_t v = 0;
  for (int i = 0; i < 100 && v != 6; ++i) {
    v = live();
    if (v != 6) std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(v, 6u);
  EXPECT_EQ(server->Terminate(), 0);
  const std::string log = ReadFile(dir_ / "serve.log");
  EXPECT_EQ(log.find("version 5"), std::string::npos) << log;  // never seen, not even rejected
}

}  // namespace
}  // namespace ctab::dds
