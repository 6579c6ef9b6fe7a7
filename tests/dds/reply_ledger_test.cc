// ReplyLedger: the client's count of queries sent, answered in time,
// answered late and never answered (runtime/dds/reply_ledger.h).
#include "runtime/dds/reply_ledger.h"

#include <gtest/gtest.h>

namespace ctab::dds {
namespace {

TEST(ReplyLedgerTest, CountsOnTimeLateAndUnanswered) {
  ReplyLedger l;
  for (int i = 0; i < 5; ++i) l.Sent();
  l.OnTime();             // seq 1
  l.OnTime();             // seq 2
  l.GaveUp(3);
  l.GaveUp(4);
  l.GaveUp(5);
  EXPECT_EQ(l.awaited(), 3u);
  EXPECT_EQ(l.expired(), 0u);
  EXPECT_TRUE(l.Reply(4));   // late
  EXPECT_FALSE(l.Reply(4));  // a second server's reply: counted once
  EXPECT_FALSE(l.Reply(2));  // a duplicate of a query answered in time
  EXPECT_FALSE(l.Reply(0));
  EXPECT_EQ(l.awaited(), 2u);
  const ReplyCounts n = l.counts();
  EXPECT_EQ(n.sent, 5u);
  EXPECT_EQ(n.on_time, 2u);
  EXPECT_EQ(n.late, 1u);
  EXPECT_EQ(n.unanswered, 2u);  // 3 and 5
}

TEST(ReplyLedgerTest, AQueryBeyondTheWindowStaysUnanswered) {
  ReplyLedger l;
  const uint64_t old = 7, newer = 7 + ReplyLedger::kLateWindow;  // the same slot
  l.Sent();
  l.Sent();
  l.GaveUp(old);
  l.GaveUp(newer);
  EXPECT_EQ(l.awaited(), 1u);
  EXPECT_EQ(l.expired(), 1u);
  EXPECT_FALSE(l.Reply(old));  // too late to be told from a stray reply
  EXPECT_TRUE(l.Reply(newer));
  EXPECT_EQ(l.awaited(), 0u);
  EXPECT_EQ(l.counts().late, 1u);
  EXPECT_EQ(l.counts().unanswered, 1u);
}

}  // namespace
}  // namespace ctab::dds
