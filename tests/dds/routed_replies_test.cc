// Routed replies (docs/dds-protocol.md section 5, reply_router.h): a client
// of this version receives its own replies over a writer of its own, so a
// reader in the default partition only (a legacy client) no longer receives
// them once the overlap has passed; legacy clients, clients beyond
// --max-routed-clients and a server with routing off are served by the
// broadcast writer as before; a client that joins while others run loses
// nothing while it discovers its routed writer.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>
#include <vector>

#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/reply_router.h"
#include "runtime/dds/server.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/reply_endpoints.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr auto kDiscovery = 20s;
// Generous: a query is answered in well under a millisecond on loopback;
// the counts below must not depend on the machine's load.
constexpr auto kDeadline = 5s;
constexpr auto kGrace = 5s;
const double kTcp[6] = {0.0, 0.0, -0.7, 0.0, 0.0, -0.7};

// A reader of the reply topic with the protocol's reply QoS and no filter,
// in the default partition only (a client of an earlier version), or in
// the partitions given.
class RawReplyReader {
 public:
  RawReplyReader(const DdsOptions& dds, std::vector<std::string> partitions = {}) {
    auto pp = CreateParticipant(dds);
    EXPECT_TRUE(pp.ok());
    if (!pp.ok()) return;
    pp_ = *pp;
    dds_entity_t parent = pp_;
    if (!partitions.empty()) {
      std::vector<const char*> names;
      for (const std::string& p : partitions) names.push_back(p.c_str());
      dds_qos_t* sq = dds_create_qos();
      dds_qset_partition(sq, static_cast<uint32_t>(names.size()), names.data());
      parent = dds_create_subscriber(pp_, sq, nullptr);
      dds_delete_qos(sq);
      EXPECT_GT(parent, 0);
    }
    const dds_entity_t rt = testing::ReplyTopic(pp_, "test_cell");
    EXPECT_GT(rt, 0);
    reader_ = testing::ReplyReader(parent, rt);
    EXPECT_GT(reader_, 0);
  }
  ~RawReplyReader() {
    if (pp_ > 0) dds_delete(pp_);
  }
  bool Matched() const {
    dds_subscription_matched_status_t m{};
    return dds_get_subscription_matched_status(reader_, &m) == 0 && m.current_count >= 1;
  }
  // Takes everything there is; counts valid replies per client id.
  void Drain() {
    ctab_dds_Reply samples[32];
    void* ptrs[32];
    dds_sample_info_t infos[32];
    for (int i = 0; i < 32; ++i) ptrs[i] = &samples[i];
    for (;;) {
      const dds_return_t n = dds_take(reader_, ptrs, infos, 32, 32);
      ASSERT_GE(n, 0);
      if (n == 0) return;
      for (int i = 0; i < n; ++i) {
        if (infos[i].valid_data) ++received_[samples[i].client_id];
      }
    }
  }
  uint64_t ReceivedFor(uint64_t client_id) const {
    const auto it = received_.find(client_id);
    return it == received_.end() ? 0 : it->second;
  }
  void Clear() { received_.clear(); }
  dds_entity_t reader() const { return reader_; }

 private:
  dds_entity_t pp_ = 0, reader_ = 0;
  std::map<uint64_t, uint64_t> received_;
};

class RoutedRepliesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    static const std::map<std::string, int> kDomains = {
        {"LegacyReaderStopsReceivingARoutedClientsReplies", 225},
        {"LegacyClientGetsEveryReply", 226},
        {"RoutingOffBroadcastsEveryReply", 227},
        {"ClientsJoiningWhileOthersRunLoseNothing", 228},
        {"ClientsBeyondTheBoundAreBroadcastAndReleasedOnesDeleted", 229},
        {"AClientQueryingWithoutPauseIsSwitchedToItsRoutedWriter", 224}};
    dds_.domain = testing::TestDomain(kDomains);
    ASSERT_GE(dds_.domain, 0);
    dds_.config_path = testing::LoopbackConfig();
    dir_ = testing::ScratchDir("ctab_dds_routed_replies");
    table_path_ = (dir_ / "t.ctab").string();
    std::ofstream(table_path_, std::ios::binary) << testing::MakeTable({.variant = 0});
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(dir_);
  }
  void StartServer(const ReplyRouterOptions& routing, ClientLimitOptions limits = {}) {
    ServerOptions o;
    o.cell = "test_cell";
    o.table_path = table_path_;
    limits.rate = 0;  // several clients in one process
    limits.new_client_rate = 0;
    o.client_limits = limits;
    o.routing = routing;
    o.dds = dds_;
    o.log = false;
    auto s = Server::Start(o);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    server_ = std::move(*s);
  }
  std::unique_ptr<Client> Connect(bool routed = true) {
    ClientOptions o;
    o.cell = "test_cell";
    o.dds = dds_;
    o.deadline = kDeadline;
    o.routed_replies = routed;
    o.log = false;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return nullptr;
    Status s = (*c)->WaitForService(kDiscovery);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return std::move(*c);
  }
  // n queries, 16 in flight; every answer must be the table's (free).
  static void Ask(Client& c, int n) {
    std::vector<uint64_t> seqs;
    for (int i = 0; i < n;) {
      seqs.clear();
      for (int k = 0; k < 16 && i < n; ++k, ++i) {
        auto s = c.Send(kTcp, 2, nullptr);
        ASSERT_TRUE(s.ok()) << s.status().ToString();
        seqs.push_back(*s);
      }
      for (uint64_t s : seqs) {
        auto r = c.Collect(s, kDeadline);
        ASSERT_TRUE(r.ok());
        ASSERT_EQ(r->status, CTAB_FREE) << "query " << s;
      }
    }
  }
  // Queries from each client until the server has switched `switched`
  // clients to their routed writer alone (a reply after the overlap asks
  // for the acknowledgement; the answer comes back from the router's
  // thread, later under load).
  void AskUntilSwitched(const std::vector<Client*>& clients, uint64_t switched) {
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (server_->counters().routed_switched < switched &&
           std::chrono::steady_clock::now() < until) {
      for (Client* c : clients) ASSERT_NO_FATAL_FAILURE(Ask(*c, 1));
      std::this_thread::sleep_for(20ms);
    }
    ASSERT_EQ(server_->counters().routed_switched, switched) << "not switched within 10 s";
  }
  // Every query sent was answered in time, and each counted once.
  static void ExpectNoneLost(Client& c) {
    auto n = c.Settle(kGrace);
    ASSERT_TRUE(n.ok());
    EXPECT_EQ(n->on_time, n->sent);
    EXPECT_EQ(n->late, 0u);
    EXPECT_EQ(n->unanswered, 0u);
    EXPECT_EQ(c.misrouted(), 0u);
    EXPECT_EQ(c.disagreements(), 0u);
  }

  DdsOptions dds_;
  fs::path dir_;
  std::string table_path_;
  std::unique_ptr<Server> server_;
};

TEST_F(RoutedRepliesTest, LegacyReaderStopsReceivingARoutedClientsReplies) {
  ReplyRouterOptions routing;
  routing.overlap_ns = 200'000'000;
  ASSERT_NO_FATAL_FAILURE(StartServer(routing));
  RawReplyReader legacy(dds_);
  ASSERT_TRUE(testing::WaitFor([&] { return legacy.Matched(); }));
  auto a = Connect();
  ASSERT_TRUE(a);
  // Into the overlap and past it: the legacy reader sees some of a's
  // replies (the broadcast copies) at first.
  ASSERT_NO_FATAL_FAILURE(Ask(*a, 200));
  std::this_thread::sleep_for(600ms);
  ASSERT_NO_FATAL_FAILURE(AskUntilSwitched({a.get()}, 1));  // past the overlap
  std::this_thread::sleep_for(200ms);
  legacy.Drain();
  legacy.Clear();
  ASSERT_NO_FATAL_FAILURE(Ask(*a, 2000));
  ASSERT_NO_FATAL_FAILURE(ExpectNoneLost(*a));
  // Whatever was broadcast would have arrived by now.
  std::this_thread::sleep_for(500ms);
  legacy.Drain();
  EXPECT_EQ(legacy.ReceivedFor(a->client_id()), 0u)
      << "a reader in the default partition received a routed client's replies";
  const ServerCounters n = server_->counters();
  EXPECT_EQ(n.routed_created, 1u);
  EXPECT_EQ(n.routed_clients, 1u);
}

TEST_F(RoutedRepliesTest, AClientQueryingWithoutPauseIsSwitchedToItsRoutedWriter) {
  // A 1 kHz controller's client against `ctab serve` in another process
  // (in one process Cyclone delivers without acknowledgements, which the
  // switch waits for): its server writes to it every millisecond and
  // never pauses. It must still be switched to its routed writer alone
  // within a few seconds, or every client keeps receiving every reply.
  const std::string log = (dir_ / "serve.log").string();
  testing::ChildProcess server({testing::Bin("runtime/tools/ctab"), "serve", "--cell",
                                "test_cell", "--table", table_path_, "--domain",
                                std::to_string(dds_.domain), "--config", dds_.config_path,
                                "--routed-overlap-ms", "200", "--max-query-rate", "0"},
                               log);
  ASSERT_TRUE(server.running());
  RawReplyReader legacy(dds_);
  ASSERT_TRUE(testing::WaitFor([&] { return legacy.Matched(); })) << testing::ReadFile(log);
  auto a = Connect();
  ASSERT_TRUE(a) << testing::ReadFile(log);
  // Switched: a quiet half second on the default partition for a's replies.
  int quiet_ms = 0;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (quiet_ms < 500 && std::chrono::steady_clock::now() < until) {
    for (int k = 0; k < 100; ++k) {
      ASSERT_NO_FATAL_FAILURE(Ask(*a, 1));
      std::this_thread::sleep_for(900us);
    }
    legacy.Drain();
    quiet_ms = legacy.ReceivedFor(a->client_id()) == 0 ? quiet_ms + 100 : 0;
    legacy.Clear();
  }
  EXPECT_GE(quiet_ms, 500) << "a's replies still broadcast after 10 s at 1 kHz";
  ASSERT_NO_FATAL_FAILURE(ExpectNoneLost(*a));
  EXPECT_EQ(server.Terminate(), 0);
  EXPECT_NE(testing::ReadFile(log).find("1 clients switched to theirs alone"), std::string::npos)
      << testing::ReadFile(log);
}

TEST_F(RoutedRepliesTest, LegacyClientGetsEveryReply) {
  ASSERT_NO_FATAL_FAILURE(StartServer({}));
  // A client of an earlier version (its reader in the default partition
  // only) next to a routed one, and a raw reader like the interop clients'.
  RawReplyReader raw(dds_);
  ASSERT_TRUE(testing::WaitFor([&] { return raw.Matched(); }));
  auto legacy = Connect(/*routed=*/false);
  auto routed = Connect();
  ASSERT_TRUE(legacy && routed);
  ASSERT_NO_FATAL_FAILURE(Ask(*legacy, 1000));
  ASSERT_NO_FATAL_FAILURE(Ask(*routed, 1000));
  ASSERT_NO_FATAL_FAILURE(Ask(*legacy, 1000));
  ASSERT_NO_FATAL_FAILURE(ExpectNoneLost(*legacy));
  ASSERT_NO_FATAL_FAILURE(ExpectNoneLost(*routed));
  // The raw reader receives every reply to the legacy client (its probes'
  // too: WaitForService sends at least one).
  ASSERT_TRUE(testing::WaitFor([&] {
    raw.Drain();
    return raw.ReceivedFor(legacy->client_id()) >= 2000;
  }));
  // A routed writer was made for each; the legacy one never matched.
  EXPECT_EQ(server_->counters().routed_created, 2u);
}

TEST_F(RoutedRepliesTest, RoutingOffBroadcastsEveryReply) {
  ReplyRouterOptions routing;
  routing.max_routed = 0;
  ASSERT_NO_FATAL_FAILURE(StartServer(routing));
  // The client's reader is in {"", its own partition}: the server's writer,
  // created without a partition QoS, is in the default partition and
  // matches it through "".
  RawReplyReader raw(dds_);
  ASSERT_TRUE(testing::WaitFor([&] { return raw.Matched(); }));
  auto a = Connect();
  ASSERT_TRUE(a);
  ASSERT_NO_FATAL_FAILURE(Ask(*a, 2000));
  ASSERT_NO_FATAL_FAILURE(ExpectNoneLost(*a));
  ASSERT_TRUE(testing::WaitFor([&] {
    raw.Drain();
    return raw.ReceivedFor(a->client_id()) >= 2000;
  }));
  EXPECT_EQ(server_->counters().routed_created, 0u);
}

TEST(RoutedReplyPartitions, ADefaultPartitionWriterReachesTheRoutedReader) {
  // An old-style writer (no partition QoS at all, the participant's
  // implicit publisher) and a reader in {"", "ctab.reply.<id>"}.
  testing::UseProcessTag();
  DdsOptions dds;
  dds.domain = 224;
  dds.config_path = testing::LoopbackConfig();
  RawReplyReader reader(dds, {"", RoutedReplyPartition(0x0123456789abcdefull)});
  ASSERT_GT(reader.reader(), 0);
  auto pp = CreateParticipant(dds);
  ASSERT_TRUE(pp.ok());
  const dds_entity_t rt = testing::ReplyTopic(*pp, "test_cell");
  ASSERT_GT(rt, 0);
  const dds_entity_t w = testing::ReplyWriter(*pp, rt);
  ASSERT_GT(w, 0);
  ASSERT_TRUE(testing::WaitFor([&] {
    dds_publication_matched_status_t m{};
    return reader.Matched() && dds_get_publication_matched_status(w, &m) == 0 &&
           m.current_count >= 1;
  }));
  ctab_dds_Reply r;
  std::memset(&r, 0, sizeof r);
  r.client_id = 42;
  for (r.seq = 1; r.seq <= 10; ++r.seq) ASSERT_EQ(dds_write(w, &r), 0);
  EXPECT_TRUE(testing::WaitFor([&] {
    reader.Drain();
    return reader.ReceivedFor(42) == 10;
  })) << reader.ReceivedFor(42);
  // And a writer in another client's partition does not reach it.
  const std::string other = RoutedReplyPartition(1);
  const char* names[1] = {other.c_str()};
  dds_qos_t* pq = dds_create_qos();
  dds_qset_partition(pq, 1, names);
  dds_entity_t pub = dds_create_publisher(*pp, pq, nullptr);
  dds_delete_qos(pq);
  const dds_entity_t w2 = testing::ReplyWriter(pub, rt);
  ASSERT_GT(w2, 0);
  std::this_thread::sleep_for(500ms);
  dds_publication_matched_status_t m{};
  ASSERT_EQ(dds_get_publication_matched_status(w2, &m), 0);
  EXPECT_EQ(m.current_count, 0u);
  dds_delete(*pp);
}

// What a ReplyRouter needs and nothing else: a participant on the test
// domain, the reply topic and the broadcast writer (the participant is
// deleted with them at the end of the test).
struct RouterAlone {
  void Open(int domain) {
    testing::UseProcessTag();
    DdsOptions dds;
    dds.domain = domain;
    dds.config_path = testing::LoopbackConfig();
    auto pp = CreateParticipant(dds);
    ASSERT_TRUE(pp.ok());
    participant = *pp;
    topic = testing::ReplyTopic(participant, "test_cell");
    ASSERT_GT(topic, 0);
    broadcast = testing::ReplyWriter(participant, topic);
    ASSERT_GT(broadcast, 0);
  }
  ~RouterAlone() {
    if (participant > 0) dds_delete(participant);
  }
  dds_entity_t participant = 0, topic = 0, broadcast = 0;
};

TEST(ReplyRouterCreation, WritersAreMadeOffTheCallersThreadAndDroppedIfReleasedMeanwhile) {
  // The router alone: Write never waits for a routed writer (the reply is
  // broadcast until it is there), a client released while its writer is
  // being made gets none, and one that stays gets its own.
  RouterAlone parts;
  ASSERT_NO_FATAL_FAILURE(parts.Open(223));
  const dds_entity_t pp = parts.participant, rt = parts.topic, broadcast = parts.broadcast;
  {
    ReplyRouter router(pp, rt, broadcast, ReplyRouterOptions{});
    ctab_dds_Reply r;
    std::memset(&r, 0, sizeof r);
    r.client_id = 7;
    r.seq = 1;
    ASSERT_EQ(router.Write(r, MonotonicNs()), 0);
    router.Release(7);  // before (or while) its writer is made
    r.client_id = 8;
    ASSERT_EQ(router.Write(r, MonotonicNs()), 0);
    ASSERT_TRUE(testing::WaitFor([&] { return router.created() == 2; }));
    EXPECT_EQ(router.create_failures(), 0u);
    // The next write takes both in: 7's is deleted, 8's is 8's route.
    r.seq = 2;
    ASSERT_EQ(router.Write(r, MonotonicNs()), 0);
    EXPECT_EQ(router.routed(), 1u);
    // Deleted on the router's thread too.
    EXPECT_TRUE(testing::WaitFor([&] { return router.deleted() == 1; }));
    router.Release(8);
    EXPECT_EQ(router.routed(), 0u);
    EXPECT_TRUE(testing::WaitFor([&] { return router.deleted() == 2; }));
  }
}

TEST(ReplyRouterCreation, ClientsComingAndGoingLeaveNoWriterBehind) {
  // A soak's clients in miniature (without their readers): every routed
  // writer made is deleted once its client is released, whether the
  // release came before the writer was there or after it was in use.
  RouterAlone parts;
  ASSERT_NO_FATAL_FAILURE(parts.Open(225));
  const dds_entity_t pp = parts.participant, rt = parts.topic, broadcast = parts.broadcast;
  {
    ReplyRouterOptions o;
    o.max_routed = 4;
    o.max_creations_per_s = 1000;
    ReplyRouter router(pp, rt, broadcast, o);
    ctab_dds_Reply r;
    std::memset(&r, 0, sizeof r);
    constexpr uint64_t kClients = 24;
    for (uint64_t k = 0; k < kClients; ++k) {
      r.client_id = 1000 + k;
      r.seq = 1;
      ASSERT_EQ(router.Write(r, MonotonicNs()), 0);
      if (k % 2 == 1) {
        // This one's writer is made and taken in before it leaves.
        ASSERT_TRUE(testing::WaitFor([&] { return router.created() == k + 1; }));
        r.seq = 2;
        ASSERT_EQ(router.Write(r, MonotonicNs()), 0);
        EXPECT_EQ(router.routed(), 1u) << "client " << k;
      }
      router.Release(r.client_id);
      EXPECT_EQ(router.routed(), 0u) << "client " << k;
    }
    ASSERT_TRUE(testing::WaitFor([&] { return router.created() == kClients; }));
    // A last client's write takes in the writers made after their client
    // left; they are deleted there.
    r.client_id = 1;
    ASSERT_EQ(router.Write(r, MonotonicNs()), 0);
    router.Release(1);
    ASSERT_TRUE(testing::WaitFor([&] { return router.created() == kClients + 1; }));
    r.client_id = 2;
    ASSERT_EQ(router.Write(r, MonotonicNs()), 0);
    router.Release(2);
    EXPECT_EQ(router.create_failures(), 0u);
    EXPECT_EQ(router.routed(), 0u);
    // Client 2's writer, taken in by no later write, goes with the router.
    EXPECT_TRUE(testing::WaitFor([&] { return router.deleted() == kClients + 1; }));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_EQ(router.deleted(), kClients + 1);
  }
}

TEST_F(RoutedRepliesTest, ClientsJoiningWhileOthersRunLoseNothing) {
  ASSERT_NO_FATAL_FAILURE(StartServer({}));
  RawReplyReader legacy(dds_);
  ASSERT_TRUE(testing::WaitFor([&] { return legacy.Matched(); }));
  // Two clients query all along; five others join one after the other and
  // ask at once, in the window where the server's routed writer for them
  // may have matched before their reader knows it.
  std::atomic<bool> stop{false};
  std::vector<std::thread> running;
  std::vector<ReplyCounts> counts(2);
  for (int k = 0; k < 2; ++k) {
    running.emplace_back([&, k] {
      auto c = Connect();
      if (!c) return;
      while (!stop.load()) {
        auto r = c->Query(kTcp, 2, nullptr, kDeadline);
        if (!r.ok() || r->status != CTAB_FREE) break;
      }
      auto n = c->Settle(kGrace);
      if (n.ok()) counts[k] = *n;
    });
  }
  for (int join = 0; join < 5; ++join) {
    auto c = Connect();
    ASSERT_TRUE(c);
    ASSERT_NO_FATAL_FAILURE(Ask(*c, 600));
    // Each copy counted once: ExpectNoneLost checks on_time == sent and no
    // late reply (the same server's second copy is neither).
    ASSERT_NO_FATAL_FAILURE(ExpectNoneLost(*c)) << "join " << join;
    EXPECT_EQ(c->late(), 0u) << "join " << join;
    // Within the overlap (1 s, longer than these queries take) the replies
    // went to the broadcast writer too, which the legacy reader sees.
    EXPECT_TRUE(testing::WaitFor([&] {
      legacy.Drain();
      return legacy.ReceivedFor(c->client_id()) > 0;
    })) << "join " << join << ": no reply went over both writers";
  }
  stop = true;
  for (std::thread& t : running) t.join();
  for (const ReplyCounts& n : counts) {
    EXPECT_GT(n.sent, 0u);
    EXPECT_EQ(n.on_time, n.sent);
    EXPECT_EQ(n.unanswered, 0u);
  }
}

TEST_F(RoutedRepliesTest, ClientsBeyondTheBoundAreBroadcastAndReleasedOnesDeleted) {
  ReplyRouterOptions routing;
  routing.max_routed = 2;
  routing.overlap_ns = 100'000'000;
  ClientLimitOptions limits;
  limits.idle_ns = 500'000'000;
  ASSERT_NO_FATAL_FAILURE(StartServer(routing, limits));
  RawReplyReader raw(dds_);
  ASSERT_TRUE(testing::WaitFor([&] { return raw.Matched(); }));
  std::vector<std::unique_ptr<Client>> clients;
  for (int k = 0; k < 5; ++k) {
    clients.push_back(Connect());
    ASSERT_TRUE(clients.back());
  }
  // Past the routed clients' overlap: from here on the raw reader gets
  // only the broadcast clients' replies.
  for (auto& c : clients) ASSERT_NO_FATAL_FAILURE(Ask(*c, 1));
  std::this_thread::sleep_for(400ms);
  std::vector<Client*> all;
  for (auto& c : clients) all.push_back(c.get());
  ASSERT_NO_FATAL_FAILURE(AskUntilSwitched(all, 2));  // the two routed ones
  std::this_thread::sleep_for(200ms);
  raw.Drain();
  raw.Clear();
  for (int round = 0; round < 3; ++round) {
    for (auto& c : clients) ASSERT_NO_FATAL_FAILURE(Ask(*c, 200));
  }
  for (auto& c : clients) ASSERT_NO_FATAL_FAILURE(ExpectNoneLost(*c));
  EXPECT_EQ(server_->counters().routed_clients, 2u);
  // Three clients are served by broadcast: the raw reader gets all of
  // their replies.
  int broadcast = 0, routed = 0;
  ASSERT_TRUE(testing::WaitFor([&] {
    raw.Drain();
    broadcast = routed = 0;
    for (auto& c : clients) {
      const uint64_t got = raw.ReceivedFor(c->client_id());
      broadcast += got == 600 ? 1 : 0;
      routed += got == 0 ? 1 : 0;
    }
    return broadcast == 3 && routed == 2;
  })) << broadcast << " broadcast, " << routed << " routed";
  // Idle clients are released, and their routed writers deleted.
  EXPECT_TRUE(testing::WaitFor([&] { return server_->counters().routed_clients == 0; }, 10s));
  EXPECT_EQ(server_->counters().routed_created, 2u);
}

}  // namespace
}  // namespace ctab::dds
