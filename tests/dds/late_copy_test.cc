// A late reply never counts for another query, nor ends a lost service
// it was not sent in. The client keeps
// its queries in a ring of kMaxInFlight slots (seq % kMaxInFlight) and
// remembers, per slot, which servers answered the query it collected last
// there, so that a second copy of that reply (a server answering over its
// broadcast and its routed writer, or a second server) is dropped. Such a
// copy can arrive much later: a routed writer's backlog is retransmitted
// once the reader has discovered it, hundreds of replies at once. By then
// the slot holds query seq + kMaxInFlight, whose own reply must still be
// taken, with its own fields.
//
// The server here is scripted, in process: it answers every query like
// `ctab serve` (probes with the probe status), and for the queries the
// test names it first writes a copy of the reply to the query one ring
// earlier, from its own writer or from a second participant's.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <set>
#include <thread>

#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "runtime/dds/dds_env.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/reply_endpoints.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

using namespace std::chrono_literals;

constexpr char kCell[] = "test_cell";
const double kTcp[6] = {0.0, 0.0, -0.7, 0.0, 0.0, -0.7};

// The answer the script gives query seq: collision on pair 0 for odd
// sequence numbers, free for even ones; table_version = seq, so a result
// carrying another query's fields shows.
ctab_dds_Reply ScriptedReply(uint64_t client_id, uint64_t seq, bool probe) {
  ctab_dds_Reply r;
  std::memset(&r, 0, sizeof r);
  r.client_id = client_id;
  r.seq = seq;
  r.status = probe ? ctab_dds_kStatusProbe : (seq % 2 == 1 ? CTAB_COLLISION : CTAB_FREE);
  r.pairs = r.status == CTAB_COLLISION ? 1 : 0;
  r.table_version = seq;
  return r;
}

// A participant with a reply writer on the cell's reply topic (the
// protocol's QoS, default partition).
struct ReplyWriter {
  explicit ReplyWriter(const DdsOptions& dds) {
    auto pp = CreateParticipant(dds);
    EXPECT_TRUE(pp.ok());
    if (!pp.ok()) return;
    participant = *pp;
    const dds_entity_t rt = testing::ReplyTopic(participant, kCell);
    EXPECT_GT(rt, 0);
    writer = testing::ReplyWriter(participant, rt);
    EXPECT_GT(writer, 0);
  }
  ~ReplyWriter() {
    if (participant > 0) dds_delete(participant);
  }
  dds_entity_t participant = 0, writer = 0;
};

// Answers every query on its own thread; before answering a query in
// `copy_before`, writes a copy of the reply to seq - kMaxInFlight from
// `copier` (its own writer, or another participant's).
class ScriptedServer {
 public:
  ScriptedServer(const DdsOptions& dds, std::set<uint64_t> copy_before,
                 const ReplyWriter* copier = nullptr)
      : own_(dds), copier_(copier != nullptr ? copier : &own_),
        copy_before_(std::move(copy_before)) {
    const dds_entity_t qt = dds_create_topic(own_.participant, &ctab_dds_Query_desc,
                                             QueryTopicName(kCell).c_str(), nullptr, nullptr);
    EXPECT_GT(qt, 0);
    dds_qos_t* q = QueryReaderQos();
    reader_ = dds_create_reader(own_.participant, qt, q, nullptr);
    dds_delete_qos(q);
    EXPECT_GT(reader_, 0);
    thread_ = std::thread([this] { Loop(); });
  }
  ~ScriptedServer() {
    stop_ = true;
    thread_.join();
  }
  int copies_written() const { return copies_.load(); }
  // Off: queries are taken and dropped (a stalled server).
  void set_answering(bool on) { answering_ = on; }
  uint64_t client_id() const { return client_id_.load(); }
  // A reply to `seq` of the last client that asked, written now.
  void WriteReply(uint64_t seq) {
    const ctab_dds_Reply r = ScriptedReply(client_id_.load(), seq, false);
    EXPECT_EQ(dds_write(own_.writer, &r), 0);
  }

 private:
  void Loop() {
    ctab_dds_Query q;
    void* ptr = &q;
    dds_sample_info_t info;
    while (!stop_) {
      const dds_return_t n = dds_take(reader_, &ptr, &info, 1, 1);
      if (n <= 0) {
        dds_sleepfor(DDS_USECS(200));
        continue;
      }
      if (!info.valid_data) continue;
      client_id_ = q.client_id;
      if (!answering_) continue;
      if (copy_before_.count(q.seq) != 0) {
        const ctab_dds_Reply late = ScriptedReply(q.client_id, q.seq - kMaxInFlight, false);
        EXPECT_EQ(dds_write(copier_->writer, &late), 0);
        // The copy is in the client's reader before the reply it precedes
        // (two writers: no order between them otherwise).
        if (copier_ != &own_) dds_sleepfor(DDS_MSECS(50));
        ++copies_;
      }
      const ctab_dds_Reply r = ScriptedReply(q.client_id, q.seq, q.robot_count == 0);
      EXPECT_EQ(dds_write(own_.writer, &r), 0);
    }
  }

  ReplyWriter own_;
  const ReplyWriter* copier_;
  std::set<uint64_t> copy_before_;
  dds_entity_t reader_ = 0;
  std::atomic<bool> stop_{false}, answering_{true};
  std::atomic<uint64_t> client_id_{0};
  std::atomic<int> copies_{0};
  std::thread thread_;
};

class LateCopyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    dds_ = {testing::TestDomain({{"SameServersCopyDoesNotCountForTheNextQueryInItsSlot", 230},
                                 {"OtherServersCopyDoesNotCountForTheNextQueryInItsSlot", 231},
                                 {"AReplyToAQueryFromBeforeTheLossDoesNotEndIt", 232}}),
            testing::LoopbackConfig()};
  }

  std::unique_ptr<Client> Connect() {
    ClientOptions o;
    o.cell = kCell;
    o.dds = dds_;
    o.log = false;
    o.deadline = 5s;  // generous: this is about which reply counts, not when
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return nullptr;
    EXPECT_TRUE((*c)->WaitForService(20s).ok());
    return std::move(*c);
  }

  // Asks until `last` has been asked; every query must get its own reply
  // (sequence numbers go up by one from the probes' last).
  static void AskUpTo(Client& c, uint64_t last) {
    for (uint64_t previous = 0;;) {
      auto r = c.Query(kTcp, 2, nullptr);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      ASSERT_NE(r->status, CTAB_DDS_UNKNOWN) << "query " << r->seq << " unanswered";
      if (previous != 0) {
        ASSERT_EQ(r->seq, previous + 1) << "another query's result";
      }
      previous = r->seq;
      const ctab_dds_Reply want = ScriptedReply(0, r->seq, false);
      EXPECT_EQ(r->status, want.status) << "query " << r->seq;
      EXPECT_EQ(r->pairs, want.pairs) << "query " << r->seq;
      EXPECT_EQ(r->table_version, r->seq) << "query " << r->seq << " carries another's fields";
      EXPECT_FALSE(r->disagreed) << "query " << r->seq;
      if (r->seq >= last) return;
    }
  }

  DdsOptions dds_;
};

// Probes take the first sequence numbers: the copies go before queries
// well past the first ring, so each copies a collected answer.
const std::set<uint64_t> kCopyBefore = {kMaxInFlight + 40, kMaxInFlight + 41,
                                        2 * kMaxInFlight + 7};

TEST_F(LateCopyTest, SameServersCopyDoesNotCountForTheNextQueryInItsSlot) {
  ScriptedServer server(dds_, kCopyBefore);
  auto client = Connect();
  ASSERT_NE(client, nullptr);
  AskUpTo(*client, 2 * kMaxInFlight + 10);
  // Each copy came before the reply it preceded (one writer: in order) and
  // was dropped without a count: a server's second copy is not late.
  EXPECT_EQ(server.copies_written(), 3);
  EXPECT_EQ(client->late_disagreements(), 0u);
}

TEST_F(LateCopyTest, OtherServersCopyDoesNotCountForTheNextQueryInItsSlot) {
  ReplyWriter other(dds_);
  ScriptedServer server(dds_, kCopyBefore, &other);
  auto client = Connect();
  ASSERT_NE(client, nullptr);
  // Both servers' writers matched, so that the copies are not missed.
  ASSERT_TRUE(testing::WaitFor([&] {
    dds_subscription_matched_status_t sm{};
    return dds_get_subscription_matched_status(client->reply_reader_for_tests(), &sm) == 0 &&
           sm.current_count >= 2;
  }));
  AskUpTo(*client, 2 * kMaxInFlight + 10);
  EXPECT_EQ(server.copies_written(), 3);
  EXPECT_GE(client->late(), 3u);  // another server's late answers
  // The copies agree with what was collected: no disagreement either.
  EXPECT_EQ(client->late_disagreements(), 0u);
}

// The service lost, a reply to a query sent before the loss arrives (a
// second copy or a resent reply still on its way from a server that is
// gone since): the client stays in the safe state. A reply to a query sent
// since the loss ends it.
TEST_F(LateCopyTest, AReplyToAQueryFromBeforeTheLossDoesNotEndIt) {
  ScriptedServer server(dds_, {});
  auto client = Connect();
  ASSERT_NE(client, nullptr);
  AskUpTo(*client, 20);
  server.set_answering(false);
  uint64_t before_loss = 0;
  for (int i = 0; i < 10 && !client->service_lost(); ++i) {
    auto r = client->Query(kTcp, 2, nullptr, 50ms);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, CTAB_DDS_UNKNOWN);
    before_loss = r->seq;
  }
  ASSERT_TRUE(client->service_lost());
  ASSERT_EQ(client->lost_events(), 1u);
  // Replies to a collected query and to one that timed out before the loss.
  server.WriteReply(10);
  server.WriteReply(before_loss);
  for (int i = 0; i < 20; ++i) {  // 200 ms: both are in the client's reader
    auto r = client->Query(kTcp, 2, nullptr, 10ms);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, CTAB_DDS_UNKNOWN);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(client->service_lost());
  EXPECT_EQ(client->lost_events(), 1u);
  // Taken: the timed-out query's as late, the collected one's as the
  // server's second copy.
  EXPECT_GE(client->late(), 1u);

  server.set_answering(true);
  // While lost a query answers at once; its reply ends the loss once it
  // arrives (within the next queries).
  bool back = false;
  for (int i = 0; i < 2000 && !back; ++i) {
    auto r = client->Query(kTcp, 2, nullptr, 100ms);
    ASSERT_TRUE(r.ok());
    back = r->status != CTAB_DDS_UNKNOWN;
    if (!back) std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(back);
  EXPECT_FALSE(client->service_lost());
  EXPECT_EQ(client->lost_events(), 1u);
}

}  // namespace
}  // namespace ctab::dds
