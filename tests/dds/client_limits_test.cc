// ClientLimits: the token bucket per source, the bounded set of registered
// clients (per source and in all), idle release, bounded sources. Pure
// bookkeeping, no DDS; time is passed in.
#include "runtime/dds/client_limits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace ctab::dds {
namespace {

constexpr int64_t kMs = 1000000;
constexpr int64_t kSec = 1000000000;

ClientLimitOptions Small() {
  ClientLimitOptions o;
  o.max_clients = 8;
  o.max_per_source = 4;
  o.max_sources = 3;
  o.idle_ns = 10 * kSec;
  o.rate = 1000;  // per second
  o.burst = 10;
  o.new_client_rate = 0;  // NewClientIdsAreRateLimitedPerSource has its own
  return o;
}

TEST(ClientLimitsTest, BucketAdmitsBurstThenRate) {
  ClientLimits l(Small());
  int admitted = 0;
  for (int i = 0; i < 100; ++i) admitted += l.Admit(1, 42, 0);
  EXPECT_EQ(admitted, 10);  // the burst, all at t = 0
  EXPECT_EQ(l.refused(), 90u);
  // 1000/s: 5 ms later, 5 more.
  admitted = 0;
  for (int i = 0; i < 100; ++i) admitted += l.Admit(1, 42, 5 * kMs);
  EXPECT_EQ(admitted, 5);
  // A long pause refills up to the burst, not beyond.
  admitted = 0;
  for (int i = 0; i < 100; ++i) admitted += l.Admit(1, 42, 100 * kSec);
  EXPECT_EQ(admitted, 10);
}

TEST(ClientLimitsTest, OneSourceFloodingDoesNotTakeAnothersShare) {
  ClientLimits l(Small());
  int64_t t = 0;
  int victim = 0, flood = 0;
  // 1 s: the flooder tries 100 queries per ms, the victim 1 per ms.
  for (int ms = 0; ms < 1000; ++ms, t += kMs) {
    for (int k = 0; k < 100; ++k) flood += l.Admit(1, 100, t);
    victim += l.Admit(2, 200, t);
  }
  EXPECT_EQ(victim, 1000);
  EXPECT_LE(flood, 1000 + 10);  // rate x 1 s + the burst
  EXPECT_GE(flood, 990);
}

TEST(ClientLimitsTest, RateZeroIsUnlimited) {
  ClientLimitOptions o = Small();
  o.rate = 0;
  ClientLimits l(o);
  for (int i = 0; i < 10000; ++i) ASSERT_TRUE(l.Admit(1, 42, 0));
  EXPECT_EQ(l.refused(), 0u);
}

TEST(ClientLimitsTest, DistinctIdsFromOneSourceChurnOnlyItsOwn) {
  ClientLimitOptions o = Small();
  o.rate = 0;
  ClientLimits l(o);
  ASSERT_TRUE(l.Admit(2, 7, 0));  // the victim, from source 2
  std::set<uint64_t> released;
  for (uint64_t id = 1000; id < 51000; ++id) {
    ASSERT_TRUE(l.Admit(1, id, static_cast<int64_t>(id)));
    for (uint64_t r : l.released()) released.insert(r);
    l.released().clear();
    ASSERT_LE(l.clients(), o.max_clients);
  }
  // Source 1 holds its 4 newest ids; the victim was never released.
  EXPECT_EQ(l.clients(), 5u);
  EXPECT_EQ(released.count(7), 0u);
  EXPECT_EQ(released.size(), 50000u - 4u);
  EXPECT_EQ(l.released_total(), 50000u - 4u);
}

TEST(ClientLimitsTest, NewClientIdsAreRateLimitedPerSource) {
  ClientLimitOptions o = Small();
  o.rate = 0;
  o.new_client_rate = 100;  // per second
  o.new_client_burst = 5;
  ClientLimits l(o);
  ASSERT_TRUE(l.Admit(2, 7, 0));  // the victim's one id
  int admitted = 0;
  for (uint64_t id = 1000; id < 1100; ++id) admitted += l.Admit(1, id, 0);
  EXPECT_EQ(admitted, 5);  // the burst
  EXPECT_EQ(l.refused(), 95u);
  // Known ids are not limited by it: the victim and the admitted ones
  // still registered (1000 gave way to 1004: max_per_source 4).
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(l.Admit(2, 7, 0));
  for (uint64_t id = 1001; id <= 1004; ++id) ASSERT_TRUE(l.Admit(1, id, 0)) << id;
  EXPECT_FALSE(l.Admit(1, 1000, 0));  // released, so new again: no token left
  // 100/s: 50 ms later, 5 more new ids; another source has its own bucket.
  admitted = 0;
  for (uint64_t id = 2000; id < 2100; ++id) admitted += l.Admit(1, id, 50 * kMs);
  EXPECT_EQ(admitted, 5);
  EXPECT_TRUE(l.Admit(3, 9, 50 * kMs));
  EXPECT_LE(l.clients(), 4u + 1u + 1u);  // source 1 holds max_per_source = 4
}

TEST(ClientLimitsTest, GlobalBoundReleasesTheLeastRecentlyHeard) {
  ClientLimitOptions o = Small();
  o.rate = 0;
  o.max_sources = 100;
  ClientLimits l(o);
  // 8 sources with one client each fill the table (8 clients).
  for (uint64_t s = 1; s <= 8; ++s) ASSERT_TRUE(l.Admit(s, 100 + s, static_cast<int64_t>(s)));
  EXPECT_EQ(l.clients(), 8u);
  // Client 101 is heard again: now 102 is the least recently heard.
  ASSERT_TRUE(l.Admit(1, 101, 20));
  ASSERT_TRUE(l.Admit(9, 109, 30));
  ASSERT_EQ(l.released().size(), 1u);
  EXPECT_EQ(l.released()[0], 102u);
  EXPECT_EQ(l.clients(), 8u);
}

TEST(ClientLimitsTest, IdleClientsAndSourcesAreReleased) {
  ClientLimits l(Small());
  ASSERT_TRUE(l.Admit(1, 11, 0));
  ASSERT_TRUE(l.Admit(2, 22, 5 * kSec));
  l.Sweep(9 * kSec);
  EXPECT_TRUE(l.released().empty());
  l.Sweep(10 * kSec);  // 11 unheard for 10 s
  ASSERT_EQ(l.released().size(), 1u);
  EXPECT_EQ(l.released()[0], 11u);
  EXPECT_EQ(l.clients(), 1u);
  EXPECT_EQ(l.sources(), 1u);  // source 1 forgotten (idle, bucket full)
  l.released().clear();
  // A client heard again stays.
  ASSERT_TRUE(l.Admit(2, 22, 14 * kSec));
  l.Sweep(20 * kSec);
  EXPECT_TRUE(l.released().empty());
  l.Sweep(24 * kSec);
  ASSERT_EQ(l.released().size(), 1u);
  EXPECT_EQ(l.clients(), 0u);
  EXPECT_EQ(l.sources(), 0u);
}

TEST(ClientLimitsTest, AnIdleSourceWithAnEmptyBucketIsKept) {
  ClientLimitOptions o = Small();
  o.rate = 0.1;  // 10 s per query: the bucket is far from full after 10 s
  ClientLimits l(o);
  for (int i = 0; i < 20; ++i) l.Admit(1, 11, 0);
  l.Sweep(11 * kSec);
  EXPECT_EQ(l.clients(), 0u);
  EXPECT_EQ(l.sources(), 1u);  // forgetting it would hand out a fresh burst
  int admitted = 0;
  for (int i = 0; i < 20; ++i) admitted += l.Admit(1, 11, 11 * kSec);
  EXPECT_EQ(admitted, 1);
}

TEST(ClientLimitsTest, SourcesAreBounded) {
  ClientLimitOptions o = Small();
  o.rate = 0;
  ClientLimits l(o);
  for (uint64_t s = 1; s <= 1000; ++s) {
    ASSERT_TRUE(l.Admit(s, s, static_cast<int64_t>(s)));
    ASSERT_LE(l.sources(), o.max_sources);
    ASSERT_LE(l.clients(), o.max_clients);
  }
  EXPECT_EQ(l.sources(), 3u);
  EXPECT_EQ(l.clients(), 3u);  // a forgotten source's clients are released
}

TEST(ClientLimitsTest, AnIdMovingToAnotherSourceIsReRegistered) {
  ClientLimitOptions o = Small();
  o.rate = 0;
  ClientLimits l(o);
  ASSERT_TRUE(l.Admit(1, 5, 0));
  ASSERT_TRUE(l.Admit(2, 5, 1));
  EXPECT_EQ(l.clients(), 1u);
  ASSERT_EQ(l.released().size(), 1u);  // unregistered once, registered again
  // Source 1 no longer counts it: 4 new ids of source 1 release none of 2's.
  l.released().clear();
  for (uint64_t id = 10; id < 14; ++id) ASSERT_TRUE(l.Admit(1, id, 2));
  EXPECT_TRUE(l.released().empty());
  EXPECT_EQ(l.clients(), 5u);
}

}  // namespace
}  // namespace ctab::dds
