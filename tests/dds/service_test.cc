// The DDS service end to end on loopback: servers, publishers and clients
// in one process, each test on its own domain id and with a per-process
// discovery tag (test_tables.h), so tests run in parallel and never see
// another run's entities.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <thread>

#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/publisher.h"
#include "runtime/dds/server.h"
#include "runtime/dds/table_cache.h"
#include "runtime/dds/version_check.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/reference_table.h"
#include "tests/dds/status_watcher.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::MakeTable;
using testing::Reference;
using testing::StatusWatcher;
using testing::TestTableSpec;
using testing::WaitFor;

constexpr auto kDiscovery = 20s;  // generous: a loaded 2-core machine
constexpr auto kReplyTimeout = 5s;

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    // One domain id per test case (distinct within this binary).
    static const std::map<std::string, int> kDomains = {
        {"ConcurrentClientsMatchInProcess", 141}, {"LateJoiningServerGetsCurrentVersion", 142},
        {"BadVersionsRejectedWhileOldServes", 143}, {"RestartLoadsCache", 144},
        {"HotSwapUnderLoadNoFailedQuery", 145},     {"NoMisroutingWithSameSequences", 146},
        {"StatusCodesAndCApi", 147},
        {"OtherModelsRefusedOldServes", 148},       {"ExpectConfigPinsModelAndCache", 149},
        {"LimitsRefuseOversizeFarAndWideVersions", 150},
        {"JunkFloodCannotFlushAGoodVersion", 151},
        {"BusyPollingAnswersTheSame", 152},
    };
    dds_.domain = testing::TestDomain(kDomains);
    ASSERT_GE(dds_.domain, 0);
    dds_.config_path = testing::LoopbackConfig();
    dir_ = testing::ScratchDir("ctab_dds_test");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<Server> StartServer(const std::string& table_path = "",
                                      const std::string& cache = "",
                                      const std::string& expect_config = "",
                                      const VersionLimits& limits = {}) {
    ServerOptions o;
    o.cell = "test_cell";
    o.table_path = table_path;
    o.cache_dir = cache;
    o.expect_config = expect_config;
    o.limits = limits;
    // These tests pipeline queries from one participant faster than the
    // default per-participant rate; the limits have their own tests
    // (client_limits_test, flood_test).
    o.client_limits.rate = 0;
    o.dds = dds_;
    o.log = false;
    o.spin = server_spin_;
    auto s = Server::Start(o);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(*s) : nullptr;
  }
  std::unique_ptr<Client> Connect(const std::string& cell = "test_cell") {
    ClientOptions o;
    o.cell = cell;
    o.dds = dds_;
    o.spin = client_spin_;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return nullptr;
    Status s = (*c)->WaitForService(kDiscovery);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return std::move(*c);
  }
  std::string WriteFile(const std::string& name, const std::string& bytes) {
    std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }

  DdsOptions dds_;
  fs::path dir_;
  std::chrono::nanoseconds server_spin_{0}, client_spin_{0};  // busy-polling
};

TEST_F(ServiceTest, ConcurrentClientsMatchInProcess) {
  const std::string bytes = MakeTable({.variant = 0});
  Reference ref(bytes);
  auto server = StartServer(WriteFile("t.ctab", bytes));
  ASSERT_TRUE(server);
  const int kClients = 4, kQueries = 400;
  std::vector<std::unique_ptr<Client>> clients;
  for (int i = 0; i < kClients; ++i) clients.push_back(Connect());
  for (auto& c : clients) ASSERT_TRUE(c);
  std::atomic<int> mismatches{0}, failures{0}, collisions{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kClients; ++i) {
    threads.emplace_back([&, i] {
      uint64_t state = 1000 + i;
      for (int q = 0; q < kQueries; ++q) {
        std::vector<double> tcp = testing::RandomTcp(2, &state);
        std::vector<double> target = testing::RandomTcp(2, &state);
        // Every 7th query: a TCP outside the workspace (negative status).
        if (q % 7 == 3) tcp[2] = -2.0;
        // Every 5th: drive robot a to the +x edge and b to the -x edge at
        // the same y, where the test table collides.
        if (q % 5 == 0) {
          tcp[0] = 0.39;
          tcp[3] = -0.39;
          tcp[4] = tcp[1];
          tcp[5] = tcp[2];
        }
        const double* tg = q % 3 == 1 ? target.data() : nullptr;
        auto r = clients[i]->Query(tcp.data(), 2, tg, kReplyTimeout);
        if (!r.ok()) {
          ++failures;
          continue;
        }
        uint64_t pairs;
        int expect = ref.Query(tcp.data(), tg, &pairs);
        if (r->status != expect || r->pairs != pairs || r->table_hash != ref.hash()) ++mismatches;
        if (r->status == CTAB_COLLISION) ++collisions;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_GT(collisions.load(), 0);  // the comparison covered both answers
  for (auto& c : clients) EXPECT_EQ(c->misrouted(), 0u);
  // The server counts a query after writing its reply: allow it to catch up.
  EXPECT_TRUE(WaitFor([&] { return server->counters().queries == uint64_t{kClients * kQueries}; }))
      << server->counters().queries;
}

// Busy-polling (ServerOptions::spin, ClientOptions::spin) only changes how
// the threads wait: every answer is still the table's, and none is lost.
TEST_F(ServiceTest, BusyPollingAnswersTheSame) {
  const std::string bytes = MakeTable({.variant = 0});
  Reference ref(bytes);
  server_spin_ = 50us;
  client_spin_ = 50us;
  auto server = StartServer(WriteFile("t.ctab", bytes));
  ASSERT_TRUE(server);
  auto client = Connect();
  ASSERT_TRUE(client);
  int mismatches = 0, failures = 0, collisions = 0;
  uint64_t state = 77;
  const int kQueries = 600;
  for (int q = 0; q < kQueries; ++q) {
    std::vector<double> tcp = testing::RandomTcp(2, &state);
    if (q % 4 == 0) {  // where the test table collides
      tcp[0] = 0.39;
      tcp[3] = -0.39;
      tcp[4] = tcp[1];
      tcp[5] = tcp[2];
    }
    auto r = client->Query(tcp.data(), 2, nullptr, kReplyTimeout);
    if (!r.ok()) {
      ++failures;
      continue;
    }
    uint64_t pairs;
    const int expect = ref.Query(tcp.data(), nullptr, &pairs);
    if (r->status != expect || r->pairs != pairs || r->table_hash != ref.hash()) ++mismatches;
    if (r->status == CTAB_COLLISION) ++collisions;
  }
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(collisions, 0);  // both answers compared
  EXPECT_EQ(client->misrouted(), 0u);
  EXPECT_TRUE(WaitFor([&] { return server->counters().queries == uint64_t{kQueries}; }))
      << server->counters().queries;
}

TEST_F(ServiceTest, LateJoiningServerGetsCurrentVersion) {
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok()) << pub.status().ToString();
  const std::string v1 = MakeTable({.variant = 1}), v2 = MakeTable({.variant = 2});
  ASSERT_TRUE((*pub)->Publish("test_cell", 1, v1.data(), v1.size()).ok());
  ASSERT_TRUE((*pub)->Publish("test_cell", 2, v2.data(), v2.size()).ok());
  // The server starts after both were published and has no table itself.
  auto server = StartServer();
  ASSERT_TRUE(server);
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 2; }))
      << "live version " << server->live_version();
  EXPECT_EQ(server->live_hash(), Reference(v2).hash());
  auto client = Connect();
  ASSERT_TRUE(client);
  double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  auto r = client->Query(tcp, 2, nullptr, kReplyTimeout);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->table_version, 2u);
  // Keep-last-1: version 1 was never offered to the late joiner.
  EXPECT_EQ(server->counters().versions_accepted, 1u);
  EXPECT_EQ(server->counters().versions_rejected, 0u);
}

TEST_F(ServiceTest, BadVersionsRejectedWhileOldServes) {
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  const std::string good = MakeTable({.variant = 1});
  ASSERT_TRUE((*pub)->Publish("test_cell", 5, good.data(), good.size()).ok());
  auto server = StartServer();
  ASSERT_TRUE(server);
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 5; }));
  auto client = Connect();
  ASSERT_TRUE(client);
  StatusWatcher watcher(dds_);

  std::string corrupt = MakeTable({.variant = 2});
  const uint64_t corrupt_hash = Reference(corrupt).hash();
  corrupt[corrupt.size() / 2] ^= 0x40;
  const std::string other_cell = MakeTable({.cell = "elsewhere", .variant = 3});
  const std::string older = MakeTable({.variant = 4});
  struct Bad {
    const char* name;
    std::function<Status()> publish;
    const char* reason;
  } bads[] = {
      {"corrupt", [&] { return (*pub)->PublishRaw("test_cell", 6, corrupt_hash, corrupt.data(),
                                                  corrupt.size()); }, "open failed"},
      {"other_cell", [&] {
         auto r = (*pub)->Publish("test_cell", 7, other_cell.data(), other_cell.size(), true);
         return r.ok() ? Status::Ok() : r.status();
       }, "cell 'elsewhere'"},
      {"older", [&] {
         auto r = (*pub)->Publish("test_cell", 4, older.data(), older.size());
         return r.ok() ? Status::Ok() : r.status();
       }, "not newer"},
  };
  uint64_t rejected = 0;
  double tcp[6] = {0.39, 0.1, -0.6, -0.39, 0.1, -0.6};
  for (const Bad& b : bads) {
    SCOPED_TRACE(b.name);
    ASSERT_TRUE(b.publish().ok());
    ++rejected;
    ASSERT_TRUE(WaitFor([&] { return server->counters().versions_rejected == rejected; }));
    EXPECT_NE(server->last_rejection().find(b.reason), std::string::npos)
        << server->last_rejection();
    // The status topic reports it.
    ctab_dds_ServerStatus st;
    ASSERT_TRUE(WaitFor([&] {
      return watcher.Latest(server->server_id(), &st) && st.versions_rejected == rejected;
    }));
    EXPECT_NE(std::string(st.last_rejection).find(b.reason), std::string::npos)
        << st.last_rejection;
    EXPECT_EQ(st.live_version, 5u);
    // The old table keeps serving.
    auto r = client->Query(tcp, 2, nullptr, kReplyTimeout);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->table_version, 5u);
    EXPECT_GE(r->status, 0);
  }
  EXPECT_EQ(server->live_version(), 5u);
}

// Publishes bad, then checks the refusal (counter, reason on the server
// and on the status topic) and that live_version still answers, correctly.
void ExpectRefusedWhileOldServes(Server* server, StatusWatcher* watcher, Client* client,
                                 const std::function<Status()>& publish, const char* reason,
                                 uint64_t live_version, const Reference& live_ref) {
  const uint64_t rejected = server->counters().versions_rejected + 1;
  ASSERT_TRUE(publish().ok());
  ASSERT_TRUE(WaitFor([&] { return server->counters().versions_rejected == rejected; }));
  EXPECT_NE(server->last_rejection().find(reason), std::string::npos) << server->last_rejection();
  ctab_dds_ServerStatus st;
  ASSERT_TRUE(WaitFor([&] {
    return watcher->Latest(server->server_id(), &st) && st.versions_rejected == rejected;
  }));
  EXPECT_NE(std::string(st.last_rejection).find(reason), std::string::npos) << st.last_rejection;
  EXPECT_EQ(st.live_version, live_version);
  EXPECT_EQ(server->live_version(), live_version);
  // Both answers of the live table, through the server.
  const double collide[6] = {0.39, 0.1, -0.6, -0.39, 0.1, -0.6};
  const double free_tcp[6] = {-0.39, 0.1, -0.6, 0.39, 0.1, -0.6};
  for (const double* tcp : {collide, free_tcp}) {
    auto r = client->Query(tcp, 2, nullptr, kReplyTimeout);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    uint64_t pairs;
    EXPECT_EQ(r->status, live_ref.Query(tcp, nullptr, &pairs));
    EXPECT_EQ(r->pairs, pairs);
    EXPECT_EQ(r->table_version, live_version);
    EXPECT_EQ(r->table_hash, live_ref.hash());
  }
}

TEST_F(ServiceTest, OtherModelsRefusedOldServes) {
  const TestTableSpec base{.variant = 0, .config_hash = 0xabc};
  const std::string v0 = MakeTable(base);
  Reference ref(v0);
  auto server = StartServer(WriteFile("v0.ctab", v0));  // the first table pins the model
  ASSERT_TRUE(server);
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  auto client = Connect();
  ASSERT_TRUE(client);
  StatusWatcher watcher(dds_);
  auto publish = [&](TestTableSpec spec, uint64_t version) {
    return [&, spec, version] {
      const std::string b = MakeTable(spec);
      auto r = (*pub)->Publish("test_cell", version, b.data(), b.size());
      return r.ok() ? Status::Ok() : r.status();
    };
  };
  TestTableSpec s = base;
  s.variant = 1;
  s.config_hash = 0xdef;
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(), publish(s, 6), "config hash",
                              0, ref);
  s.config_hash = base.config_hash;
  s.grow_x = 0.05;
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(), publish(s, 7), "workspace", 0,
                              ref);
  s.grow_x = 0;
  s.grid_cells = 8;
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(), publish(s, 8), "grid", 0, ref);
  s.grid_cells = 4;
  s.robots = {"right", "left"};
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(), publish(s, 9), "robot 0", 0,
                              ref);
  // The same model goes live.
  s.robots = base.robots;
  ASSERT_TRUE(publish(s, 10)().ok());
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 10; }));
}

TEST_F(ServiceTest, ExpectConfigPinsModelAndCache) {
  const std::string cache = (dir_ / "cache").string();
  const TestTableSpec good{.variant = 0, .config_hash = 0x1111};
  const std::string base = MakeTable(good);
  Reference ref(base);
  {
    // A newer cache entry of another model: skipped at start.
    TableCache tc(cache, "test_cell");
    ASSERT_TRUE(tc.Init().ok());
    const std::string other = MakeTable({.variant = 2, .config_hash = 0x2222});
    ASSERT_TRUE(tc.Store(50, other.data(), other.size()).ok());
  }
  // A --table of another model does not start.
  {
    ServerOptions o;
    o.cell = "test_cell";
    o.table_path = WriteFile("other.ctab", MakeTable({.variant = 1, .config_hash = 0x3333}));
    o.expect_config = "0000000000001111";
    o.dds = dds_;
    o.log = false;
    o.spin = server_spin_;
    auto s = Server::Start(o);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.status().ToString().find("config hash"), std::string::npos)
        << s.status().ToString();
  }
  auto server = StartServer(WriteFile("base.ctab", base), cache, "0x0000000000001111");
  ASSERT_TRUE(server);
  EXPECT_EQ(server->live_version(), 0u);  // the cache entry was refused, --table served
  EXPECT_EQ(server->live_hash(), ref.hash());
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  auto client = Connect();
  ASSERT_TRUE(client);
  StatusWatcher watcher(dds_);
  const std::string other = MakeTable({.variant = 3, .config_hash = 0x2222});
  ExpectRefusedWhileOldServes(
      server.get(), &watcher, client.get(),
      [&] {
        auto r = (*pub)->Publish("test_cell", 60, other.data(), other.size());
        return r.ok() ? Status::Ok() : r.status();
      },
      "config hash", 0, ref);
}

TEST_F(ServiceTest, LimitsRefuseOversizeFarAndWideVersions) {
  const std::string v1 = MakeTable({.variant = 1});
  Reference ref(v1);
  const std::string big = MakeTable({.variant = 2, .grid_cells = 8, .fill_codes = 4000});
  const std::string nine =
      MakeTable({.robots = {"r0", "r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8"}, .variant = 2});
  // A 9-robot --table does not start (a query carries 8).
  {
    ServerOptions o;
    o.cell = "test_cell";
    o.table_path = WriteFile("nine.ctab", nine);
    o.dds = dds_;
    o.log = false;
    o.spin = server_spin_;
    auto s = Server::Start(o);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.status().ToString().find("9 robots"), std::string::npos) << s.status().ToString();
  }
  const VersionLimits limits{.max_table_bytes = 16384, .max_version_jump = kDefaultMaxVersionJump};
  ASSERT_GT(big.size(), limits.max_table_bytes);
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  ASSERT_TRUE((*pub)->Publish("test_cell", 1, v1.data(), v1.size()).ok());
  auto server = StartServer("", "", "", limits);
  ASSERT_TRUE(server);
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 1; }));
  auto client = Connect();
  ASSERT_TRUE(client);
  StatusWatcher watcher(dds_);
  auto raw = [&](const std::string& b, uint64_t version) {
    return [&, version] {
      auto r = (*pub)->Publish("test_cell", version, b.data(), b.size(), true);
      return r.ok() ? Status::Ok() : r.status();
    };
  };
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(), raw(big, 2),
                              "more than the limit", 1, ref);
  const std::string v2 = MakeTable({.variant = 2});
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(), raw(v2, ~uint64_t{0}),
                              "ahead", 1, ref);
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(),
                              raw(v2, DefaultVersionNumber() + 2 * kDefaultMaxVersionJump),
                              "ahead", 1, ref);
  ExpectRefusedWhileOldServes(server.get(), &watcher, client.get(), raw(nine, 3), "9 robots", 1,
                              ref);
  // A version a little ahead of the clock (publisher clocks differ) is fine.
  const uint64_t soon = DefaultVersionNumber() + 60000;
  ASSERT_TRUE(raw(v2, soon)().ok());
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == soon; }));
}

// Junk versions from one publisher, written as fast as it can, around a
// good version from another: the reader's history is KEEP_ALL, so the good
// sample is never replaced before the server examines it.
TEST_F(ServiceTest, JunkFloodCannotFlushAGoodVersion) {
  const std::string v1 = MakeTable({.variant = 1}), good = MakeTable({.variant = 2});
  auto honest = TablePublisher::Create(dds_);
  auto flooder = TablePublisher::Create(dds_);
  ASSERT_TRUE(honest.ok() && flooder.ok());
  ASSERT_TRUE((*honest)->Publish("test_cell", 1, v1.data(), v1.size()).ok());
  auto server = StartServer();
  ASSERT_TRUE(server);
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 1; }));
  ASSERT_TRUE(WaitFor([&] { return (*flooder)->matched_readers() > 0; }));
  std::string junk = MakeTable({.variant = 3});
  junk[junk.size() / 2] ^= 0x40;  // fails its section checksum
  const int kJunk = 200;
  for (int i = 0; i < kJunk; ++i) {
    // Newer numbers than the good one: the full open must refuse each.
    ASSERT_TRUE((*flooder)->PublishRaw("test_cell", 1000 + i, 0, junk.data(), junk.size()).ok());
    if (i == kJunk / 2) {
      ASSERT_TRUE((*honest)->Publish("test_cell", 500, good.data(), good.size()).ok());
    }
  }
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 500; }))
      << "live " << server->live_version() << ", rejected "
      << server->counters().versions_rejected;
  EXPECT_GT(server->counters().versions_rejected, 0u);
  EXPECT_EQ(server->live_hash(), Reference(good).hash());
}

TEST_F(ServiceTest, RestartLoadsCache) {
  const std::string cache = (dir_ / "cache").string();
  const std::string v7 = MakeTable({.variant = 3});
  {
    auto pub = TablePublisher::Create(dds_);
    ASSERT_TRUE(pub.ok());
    // An older file given with --table is superseded by the published version.
    auto server = StartServer(WriteFile("base.ctab", MakeTable({.variant = 0})), cache);
    ASSERT_TRUE(server);
    EXPECT_EQ(server->live_version(), 0u);
    ASSERT_TRUE((*pub)->Publish("test_cell", 7, v7.data(), v7.size()).ok());
    ASSERT_TRUE(WaitFor([&] { return server->live_version() == 7; }));
  }  // server and publisher gone
  auto server = StartServer(WriteFile("base2.ctab", MakeTable({.variant = 0})), cache);
  ASSERT_TRUE(server);
  // Loaded synchronously at start, before any DDS traffic: from the cache.
  EXPECT_EQ(server->live_version(), 7u);
  EXPECT_EQ(server->live_hash(), Reference(v7).hash());
  auto client = Connect();
  ASSERT_TRUE(client);
  double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  auto r = client->Query(tcp, 2, nullptr, kReplyTimeout);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->table_version, 7u);
}

TEST_F(ServiceTest, HotSwapUnderLoadNoFailedQuery) {
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  std::map<uint64_t, std::unique_ptr<Reference>> refs;  // by version
  std::vector<std::string> tables;
  for (int v = 0; v < 4; ++v) tables.push_back(MakeTable({.variant = v}));
  ASSERT_TRUE((*pub)->Publish("test_cell", 1, tables[1].data(), tables[1].size()).ok());
  refs[1] = std::make_unique<Reference>(tables[1]);
  for (uint64_t v = 2; v <= 12; ++v) refs[v] = std::make_unique<Reference>(tables[v % 4]);
  auto server = StartServer();
  ASSERT_TRUE(server);
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 1; }));
  const int kClients = 2;
  std::vector<std::unique_ptr<Client>> clients;
  for (int i = 0; i < kClients; ++i) clients.push_back(Connect());
  std::atomic<bool> stop{false};
  std::atomic<int> failed{0}, wrong{0}, answered{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kClients; ++i) {
    threads.emplace_back([&, i] {
      uint64_t state = 77 + i;
      const int kDepth = 8;  // pipelined
      while (!stop.load()) {
        std::vector<std::vector<double>> tcps;
        std::vector<uint64_t> seqs;
        for (int k = 0; k < kDepth; ++k) {
          tcps.push_back(testing::RandomTcp(2, &state));
          if (k % 2 == 0) {
            tcps.back()[0] = 0.39;
            tcps.back()[3] = -0.39;
            tcps.back()[4] = tcps.back()[1];
          }
          auto s = clients[i]->Send(tcps.back().data(), 2, nullptr);
          if (!s.ok()) ++failed; else seqs.push_back(*s);
        }
        for (size_t k = 0; k < seqs.size(); ++k) {
          auto r = clients[i]->Collect(seqs[k], kReplyTimeout);
          if (!r.ok() || r->status < 0) {
            ++failed;
            continue;
          }
          ++answered;
          auto it = refs.find(r->table_version);
          uint64_t pairs;
          if (it == refs.end() || it->second->Query(tcps[k].data(), nullptr, &pairs) != r->status ||
              pairs != r->pairs || it->second->hash() != r->table_hash) {
            ++wrong;
          }
        }
      }
    });
  }
  for (uint64_t v = 2; v <= 12; ++v) {
    const std::string& t = tables[v % 4];
    ASSERT_TRUE((*pub)->Publish("test_cell", v, t.data(), t.size()).ok());
    ASSERT_TRUE(WaitFor([&] { return server->live_version() == v; }));
    std::this_thread::sleep_for(20ms);
  }
  stop = true;
  for (auto& t : threads) t.join();
  EXPECT_EQ(failed.load(), 0) << "refused by the rate limit: " << server->counters().queries_refused;
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_GT(answered.load(), 100);
  EXPECT_EQ(server->counters().versions_accepted, 12u);
}

TEST_F(ServiceTest, NoMisroutingWithSameSequences) {
  const std::string bytes = MakeTable({.variant = 0});
  auto server = StartServer(WriteFile("t.ctab", bytes));
  ASSERT_TRUE(server);
  auto a = Connect(), b = Connect();
  ASSERT_TRUE(a && b);
  ASSERT_NE(a->client_id(), b->client_id());
  // A rogue participant writes replies for a third client id with the same
  // sequence numbers: neither client may ever take them.
  auto rogue_pp = CreateParticipant(dds_);
  ASSERT_TRUE(rogue_pp.ok());
  dds_entity_t rt = dds_create_topic(*rogue_pp, &ctab_dds_Reply_desc,
                                     ReplyTopicName("test_cell").c_str(), nullptr, nullptr);
  dds_qos_t* q = ReplyQos();
  dds_entity_t rogue = dds_create_writer(*rogue_pp, rt, q, nullptr);
  dds_delete_qos(q);
  // a asks where the table collides, b where it is free: same seq numbers.
  const double collide[6] = {0.39, 0.1, -0.6, -0.39, 0.1, -0.6};
  const double free_tcp[6] = {-0.39, 0.1, -0.6, 0.39, 0.1, -0.6};
  Reference ref(bytes);
  uint64_t pa, pb;
  ASSERT_EQ(ref.Query(collide, nullptr, &pa), CTAB_COLLISION);
  ASSERT_EQ(ref.Query(free_tcp, nullptr, &pb), CTAB_FREE);
  const int kRounds = 50, kDepth = 16;
  int wrong = 0;
  for (int round = 0; round < kRounds; ++round) {
    std::vector<uint64_t> sa, sb;
    for (int k = 0; k < kDepth; ++k) {
      sa.push_back(*a->Send(collide, 2, nullptr));
      sb.push_back(*b->Send(free_tcp, 2, nullptr));
      ctab_dds_Reply fake{};
      fake.client_id = a->client_id() ^ b->client_id() ^ 1;  // neither
      fake.seq = sa.back();
      fake.status = CTAB_FREE;
      dds_write(rogue, &fake);
    }
    EXPECT_EQ(sa, sb);  // the same sequence numbers on both clients
    for (int k = 0; k < kDepth; ++k) {
      auto ra = a->Collect(sa[k], kReplyTimeout);
      auto rb = b->Collect(sb[k], kReplyTimeout);
      ASSERT_TRUE(ra.ok() && rb.ok());
      if (ra->status != CTAB_COLLISION || ra->seq != sa[k]) ++wrong;
      if (rb->status != CTAB_FREE || rb->seq != sb[k]) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(a->misrouted() + b->misrouted(), 0u);  // the filter dropped the rogue's
  EXPECT_EQ(a->late() + b->late(), 0u);
  dds_delete(*rogue_pp);
}

TEST_F(ServiceTest, StatusCodesAndCApi) {
  auto server = StartServer();  // no table yet
  ASSERT_TRUE(server);
  ctab_dds_client* c = nullptr;
  ASSERT_EQ(ctab_dds_client_open("test_cell", dds_.domain, dds_.config_path.c_str(), &c), 0);
  ASSERT_EQ(ctab_dds_client_wait(c, 20000), 0);
  double tcp[9] = {0.39, 0.1, -0.6, -0.39, 0.1, -0.6, 0, 0, -0.7};
  uint64_t pairs = 0, version = 99;
  EXPECT_EQ(ctab_dds_query(c, tcp, 2, nullptr, 5000, &pairs, &version), ctab_dds_kStatusNoTable);
  auto pub = TablePublisher::Create(dds_);
  const std::string bytes = MakeTable({.variant = 0});
  ASSERT_TRUE((*pub)->Publish("test_cell", 3, bytes.data(), bytes.size()).ok());
  ASSERT_TRUE(WaitFor([&] { return server->live_version() == 3; }));
  EXPECT_EQ(ctab_dds_query(c, tcp, 2, nullptr, 5000, &pairs, &version), CTAB_COLLISION);
  EXPECT_EQ(pairs, 1u);
  EXPECT_EQ(version, 3u);
  EXPECT_EQ(ctab_dds_query(c, tcp, 3, nullptr, 5000, &pairs, &version), ctab_dds_kStatusBadRobots);
  tcp[2] = -5;  // outside
  EXPECT_EQ(ctab_dds_query(c, tcp, 2, nullptr, 5000, &pairs, &version), CTAB_E_OUTSIDE);
  EXPECT_EQ(ctab_dds_query(c, tcp, 0, nullptr, 5000, &pairs, &version), CTAB_DDS_E_ARG);
  ctab_dds_client_close(c);
  // A client of a cell nobody serves times out.
  ASSERT_EQ(ctab_dds_client_open("no_such_cell", dds_.domain, dds_.config_path.c_str(), &c), 0);
  EXPECT_EQ(ctab_dds_client_wait(c, 300), CTAB_DDS_E_TIMEOUT);
  ctab_dds_client_close(c);
}

}  // namespace
}  // namespace ctab::dds
