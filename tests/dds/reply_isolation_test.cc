// Replies are volatile (docs/dds-protocol.md section 5): a reader that
// joins late gets no reply written before it matched, and a restarted
// client never takes a reply to its previous incarnation's (or another
// client's) queries as an answer to its own.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/server.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/reference_table.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr auto kDiscovery = 20s;

class ReplyIsolationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    static const std::map<std::string, int> kDomains = {
        {"LateReaderGetsNoEarlierReplies", 123}, {"RestartedClientTakesOnlyItsOwnReplies", 124}};
    dds_.domain = testing::TestDomain(kDomains);
    ASSERT_GE(dds_.domain, 0);
    dds_.config_path = testing::LoopbackConfig();
    dir_ = testing::ScratchDir("ctab_dds_reply_isolation");
    const std::string path = (dir_ / "t.ctab").string();
    std::ofstream(path, std::ios::binary) << bytes_;
    ServerOptions o;
    o.cell = "test_cell";
    o.table_path = path;
    o.client_limits.rate = 0;  // pipelining from one participant
    o.dds = dds_;
    o.log = false;
    auto s = Server::Start(o);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    server_ = std::move(*s);
  }
  void TearDown() override {
    server_.reset();
    fs::remove_all(dir_);
  }
  std::unique_ptr<Client> Connect(bool routed_replies = true) {
    ClientOptions o;
    o.cell = "test_cell";
    o.dds = dds_;
    o.deadline = 5s;
    o.routed_replies = routed_replies;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return nullptr;
    Status s = (*c)->WaitForService(kDiscovery);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return std::move(*c);
  }

  const std::string bytes_ = testing::MakeTable({.variant = 0});
  DdsOptions dds_;
  fs::path dir_;
  std::unique_ptr<Server> server_;
};

// a collides, b is free (variant 0's pattern, as in service_test).
const double kCollide[6] = {0.39, 0.1, -0.6, -0.39, 0.1, -0.6};
const double kFree[6] = {0.0, 0.0, -0.7, 0.0, 0.0, -0.7};

TEST_F(ReplyIsolationTest, LateReaderGetsNoEarlierReplies) {
  testing::Reference ref(bytes_);
  uint64_t pairs = 0;
  ASSERT_EQ(ref.Query(kCollide, &pairs), CTAB_COLLISION);
  // A client in the default partition only: its replies go to the
  // broadcast writer, whose history the late reader below would see (a
  // routed client's replies never reach that reader: routed_replies_test).
  auto a = Connect(/*routed_replies=*/false);
  ASSERT_TRUE(a);
  for (int i = 0; i < 100; ++i) {
    auto r = a->Query(kCollide, 2, nullptr);
    ASSERT_TRUE(r.ok());
    ASSERT_EQ(r->status, CTAB_COLLISION);
  }
  // A reader that joins now, with the protocol's reply QoS and no filter:
  // it must get none of a's 100 replies (nor the probes').
  auto pp = CreateParticipant(dds_);
  ASSERT_TRUE(pp.ok());
  dds_entity_t rt = dds_create_topic(*pp, &ctab_dds_Reply_desc, ReplyTopicName("test_cell").c_str(),
                                     nullptr, nullptr);
  ASSERT_GT(rt, 0);
  dds_qos_t* q = ReplyQos();
  dds_entity_t late = dds_create_reader(*pp, rt, q, nullptr);
  dds_delete_qos(q);
  ASSERT_GT(late, 0);
  ASSERT_TRUE(testing::WaitFor([&] {
    dds_subscription_matched_status_t m{};
    return dds_get_subscription_matched_status(late, &m) == 0 && m.current_count >= 1;
  }));
  // Whatever a transient-local history would hold is delivered on the
  // match; give it time to arrive.
  dds_reader_wait_for_historical_data(late, DDS_SECS(2));
  std::this_thread::sleep_for(1s);
  ctab_dds_Reply samples[16];
  void* ptrs[16];
  dds_sample_info_t infos[16];
  for (int i = 0; i < 16; ++i) ptrs[i] = &samples[i];
  int earlier = 0;
  for (;;) {
    const dds_return_t n = dds_take(late, ptrs, infos, 16, 16);
    ASSERT_GE(n, 0);
    if (n == 0) break;
    for (int i = 0; i < n; ++i) earlier += infos[i].valid_data ? 1 : 0;
  }
  EXPECT_EQ(earlier, 0) << "a late reader received replies written before it matched";
  // It does receive what is written after it matched.
  auto r = a->Query(kCollide, 2, nullptr);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->status, CTAB_COLLISION);
  int after = 0;
  ASSERT_TRUE(testing::WaitFor([&] {
    const dds_return_t n = dds_take(late, ptrs, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data && samples[i].client_id == a->client_id()) ++after;
    }
    return after > 0;
  }));
  dds_delete(*pp);
}

TEST_F(ReplyIsolationTest, RestartedClientTakesOnlyItsOwnReplies) {
  testing::Reference ref(bytes_);
  uint64_t pairs = 0;
  ASSERT_EQ(ref.Query(kCollide, &pairs), CTAB_COLLISION);
  ASSERT_EQ(ref.Query(kFree, &pairs), CTAB_FREE);
  uint64_t old_id = 0;
  {
    // The first incarnation asks where the table collides and goes away
    // with its queries in flight: their replies (seq 2.. after the probe)
    // are written while, or after, the next one starts.
    auto a = Connect();
    ASSERT_TRUE(a);
    old_id = a->client_id();
    for (int i = 0; i < kMaxInFlight - 1; ++i) ASSERT_TRUE(a->Send(kCollide, 2, nullptr).ok());
    // Until its queries are answered: replies in the server's history.
    ASSERT_TRUE(testing::WaitFor([&] { return server_->counters().queries >= kMaxInFlight - 1; }));
  }
  // The restart asks where it is free, numbering from 1 again: a reply to
  // the old incarnation taken as its own would say collision.
  for (int round = 0; round < 3; ++round) {
    auto b = Connect();
    ASSERT_TRUE(b);
    EXPECT_NE(b->client_id(), old_id);
    for (int i = 0; i < 300; ++i) {
      auto r = b->Query(kFree, 2, nullptr);
      ASSERT_TRUE(r.ok());
      ASSERT_EQ(r->status, CTAB_FREE) << "query " << i << " of incarnation " << round;
    }
    EXPECT_EQ(b->misrouted(), 0u);
    EXPECT_EQ(b->disagreements(), 0u);
  }
}

}  // namespace
}  // namespace ctab::dds
