// A client's queries carry its query lifespan (ClientOptions::
// query_lifespan, the controller's cycle budget; client.h): a query that
// waits longer than that in a server's reader expires there unanswered,
// since its client has answered unknown already, and a new lifespan
// reaches the server by discovery. The "server"
// here is a bare query reader that takes nothing until the test says so.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/dds_env.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

using namespace std::chrono_literals;

constexpr int kDomain = 196;
constexpr int kQueries = 20;

class QueryLifespanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    dds_.domain = kDomain;
    dds_.config_path = testing::LoopbackConfig();
    auto pp = CreateParticipant(dds_);
    ASSERT_TRUE(pp.ok()) << pp.status().ToString();
    participant_ = *pp;
    dds_entity_t topic = dds_create_topic(participant_, &ctab_dds_Query_desc,
                                          QueryTopicName("test_cell").c_str(), nullptr, nullptr);
    ASSERT_GT(topic, 0);
    dds_qos_t* q = QueryReaderQos();
    reader_ = dds_create_reader(participant_, topic, q, nullptr);
    dds_delete_qos(q);
    ASSERT_GT(reader_, 0);
  }
  void TearDown() override {
    client_.reset();
    if (participant_ > 0) dds_delete(participant_);
  }

  // Queries held by the reader now; takes them.
  int TakeAll() {
    ctab_dds_Query samples[64];
    void* ptrs[64];
    dds_sample_info_t infos[64];
    for (int i = 0; i < 64; ++i) ptrs[i] = &samples[i];
    int total = 0;
    for (dds_return_t n; (n = dds_take(reader_, ptrs, infos, 64, 64)) > 0;) {
      for (int i = 0; i < n; ++i) total += infos[i].valid_data ? 1 : 0;
    }
    return total;
  }
  // The lifespan the reader sees on the client's query writer (what a
  // server's QueryAdmission looks up); -1 while unmatched.
  int64_t SeenLifespan() {
    dds_instance_handle_t pubs[4];
    if (dds_get_matched_publications(reader_, pubs, 4) != 1) return -1;
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_, pubs[0]);
    if (ep == nullptr) return -1;
    dds_duration_t d = -1;
    if (ep->qos == nullptr || !dds_qget_lifespan(ep->qos, &d)) d = -1;
    dds_builtintopic_free_endpoint(ep);
    return d;
  }
  // Sends kQueries point queries (the client has no server: each answers
  // unknown without waiting).
  void Send() {
    const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
    for (int i = 0; i < kQueries; ++i) ASSERT_TRUE(client_->Query(tcp, 2, nullptr).ok());
  }

  DdsOptions dds_;
  dds_entity_t participant_ = 0, reader_ = 0;
  std::unique_ptr<Client> client_;
};

TEST_F(QueryLifespanTest, QueriesOlderThanTheirLifespanExpireUntaken) {
  ClientOptions o;
  o.cell = "test_cell";
  o.dds = dds_;
  o.deadline = 10s;
  o.query_lifespan = 10s;
  o.log = false;
  auto c = Client::Connect(o);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  client_ = std::move(*c);
  ASSERT_TRUE(testing::WaitFor([&] { return SeenLifespan() == DDS_SECS(10); }));
  // The path is up once a query gets through (a query written before the
  // writer has matched the reader is not delivered: volatile).
  ASSERT_TRUE(testing::WaitFor([&] {
    Send();
    return TakeAll() > 0;
  }));

  // A 10 s lifespan: the queries wait in the reader.
  Send();
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(TakeAll(), kQueries);

  // A 2 ms lifespan: 50 ms later every query has expired untaken.
  ASSERT_TRUE(client_->SetQueryLifespan(2ms).ok());
  ASSERT_TRUE(testing::WaitFor([&] { return SeenLifespan() == DDS_MSECS(2); }));
  Send();
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(TakeAll(), 0);

  // Back to 10 s: they wait again.
  ASSERT_TRUE(client_->SetQueryLifespan(10s).ok());
  ASSERT_TRUE(testing::WaitFor([&] { return SeenLifespan() == DDS_SECS(10); }));
  Send();
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(TakeAll(), kQueries);
}

}  // namespace
}  // namespace ctab::dds
