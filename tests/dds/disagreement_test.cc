// Two servers for one cell that disagree (same model, different tables:
// one says free where the other says collision), in process on
// configs/dds-loopback.xml. The client turns two disagreeing replies to
// one query into a collision; with all_servers it waits for both.
#include <gtest/gtest.h>

#include <thread>

#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/server.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

using namespace std::chrono_literals;
using testing::TestTableSpec;

class DisagreementTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dds_ = {name == "FirstReplyModeTurnsDisagreementIntoCollision" ? 216 : 217,
            testing::LoopbackConfig()};
    // Variant 0 collides at (3,y,z, 0,y,z), variant 1 at (3,y,z, 0,y,z+1).
    collide0_ = testing::CellCentre(v0_, {3, 1, 1, 0, 1, 1});  // 0: collision, 1: free
    collide1_ = testing::CellCentre(v0_, {3, 1, 1, 0, 1, 2});  // 0: free, 1: collision
    free_ = testing::CellCentre(v0_, {0, 0, 0, 3, 3, 3});      // free in both
    a_ = StartServer(testing::MakeTable(v0_));
    b_ = StartServer(testing::MakeTable(v1_));
    ASSERT_TRUE(a_ && b_);
  }

  std::unique_ptr<Server> StartServer(const std::string& bytes) {
    path_.push_back(::testing::TempDir() + "disagree_" + std::to_string(path_.size()) + "_" +
                    std::to_string(dds_.domain) + ".ctab");
    FILE* f = std::fopen(path_.back().c_str(), "wb");
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    ServerOptions o;
    o.cell = "test_cell";
    o.table_path = path_.back();
    o.dds = dds_;
    o.log = false;
    auto s = Server::Start(o);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(*s) : nullptr;
  }
  std::unique_ptr<Client> Connect(bool all_servers) {
    ClientOptions o;
    o.cell = "test_cell";
    o.dds = dds_;
    o.all_servers = all_servers;
    o.deadline = 5s;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok());
    if (!c.ok() || !(*c)->WaitForService(20s).ok()) return nullptr;
    // Both servers' reply writers matched.
    for (int i = 0; i < 2000 && (*c)->ServiceAvailable(); ++i) {
      dds_subscription_matched_status_t sm;
      if (dds_get_subscription_matched_status((*c)->reply_reader_for_tests(), &sm) == 0 &&
          sm.current_count >= 2) {
        break;
      }
      dds_sleepfor(DDS_MSECS(10));
    }
    return std::move(*c);
  }
  // Sends a query and waits until both servers have answered it before
  // collecting, so both replies are there when the client takes.
  QueryResult AskBoth(Client& c, const std::vector<double>& tcp) {
    const uint64_t qa = a_->counters().queries, qb = b_->counters().queries;
    auto seq = c.Send(tcp.data(), 2, nullptr);
    EXPECT_TRUE(seq.ok());
    for (int i = 0; i < 500; ++i) {
      if (a_->counters().queries > qa && b_->counters().queries > qb) break;
      std::this_thread::sleep_for(10ms);
    }
    std::this_thread::sleep_for(50ms);  // the replies travel
    auto r = c.Collect(*seq);
    EXPECT_TRUE(r.ok());
    return r.ok() ? *r : QueryResult{};
  }

  DdsOptions dds_;
  TestTableSpec v0_{.variant = 0}, v1_{.variant = 1};
  std::vector<double> collide0_, collide1_, free_;
  std::vector<std::string> path_;
  std::unique_ptr<Server> a_, b_;
};

TEST_F(DisagreementTest, FirstReplyModeTurnsDisagreementIntoCollision) {
  auto c = Connect(false);
  ASSERT_TRUE(c);
  QueryResult r = AskBoth(*c, collide0_);
  EXPECT_EQ(r.status, CTAB_COLLISION);
  EXPECT_EQ(r.pairs, 1u);
  r = AskBoth(*c, collide1_);
  EXPECT_EQ(r.status, CTAB_COLLISION);
  EXPECT_EQ(r.pairs, 1u);
  EXPECT_EQ(c->disagreements(), 2u);
  r = AskBoth(*c, free_);  // agreement: free stays free
  EXPECT_EQ(r.status, CTAB_FREE);
  EXPECT_EQ(c->disagreements(), 2u);

  // Collected at once: the first reply decides, a disagreeing second one
  // is counted afterwards (it cannot change an answer already returned).
  const uint64_t before = c->disagreements() + c->late_disagreements();
  for (int i = 0; i < 20; ++i) {
    auto q = c->Query(collide0_.data(), 2, nullptr);
    ASSERT_TRUE(q.ok());
    EXPECT_NE(q->status, CTAB_DDS_UNKNOWN);
    std::this_thread::sleep_for(20ms);
  }
  (void)c->Query(free_.data(), 2, nullptr);  // takes what arrived meanwhile
  EXPECT_EQ(c->disagreements() + c->late_disagreements() - before, 20u);
}

TEST_F(DisagreementTest, AllServersModeWaitsForEveryServer) {
  auto c = Connect(true);
  ASSERT_TRUE(c);
  for (int i = 0; i < 20; ++i) {
    auto r = c->Query(i % 2 ? collide0_.data() : collide1_.data(), 2, nullptr);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, CTAB_COLLISION) << i;
  }
  auto r = c->Query(free_.data(), 2, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, CTAB_FREE);
  EXPECT_EQ(c->disagreements(), 20u);
  // One server stopped but still matched (its participant lives on): it
  // no longer answers, so no query is answered by all: unknown, never the
  // other server's `free` alone.
  b_->Stop();
  r = c->Query(collide1_.data(), 2, nullptr, 300ms);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, CTAB_DDS_UNKNOWN);
}

}  // namespace
}  // namespace ctab::dds
