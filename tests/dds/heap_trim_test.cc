// HeapTrim: when the server gives freed heap memory back (heap_trim.h): at
// most once per interval, only after clients were released since the last
// trim, never with interval 0. Time is passed in; what a trim returns to
// the system is not asserted here (docs/benchmarks.md has the figures).
#include "runtime/dds/heap_trim.h"

#include <gtest/gtest.h>

namespace ctab::dds {
namespace {

constexpr int64_t kSec = 1000000000;

TEST(HeapTrimTest, AtMostOncePerIntervalAndOnlyAfterReleases) {
  if (!HeapTrim::Supported()) GTEST_SKIP() << "not glibc: HeapTrim never trims";
  HeapTrim t(10 * kSec);
  const int64_t t0 = 1000 * kSec;
  EXPECT_FALSE(t.Maybe(t0, 0));               // the interval starts here
  EXPECT_FALSE(t.Maybe(t0 + 5 * kSec, 3));    // released, but too soon
  EXPECT_TRUE(t.Maybe(t0 + 10 * kSec, 3));    // both
  EXPECT_EQ(t.trims(), 1u);
  EXPECT_GE(t.longest_ns(), 0);
  EXPECT_FALSE(t.Maybe(t0 + 25 * kSec, 3));   // nothing released since
  EXPECT_FALSE(t.Maybe(t0 + 60 * kSec, 3));
  EXPECT_TRUE(t.Maybe(t0 + 61 * kSec, 4));    // long after the last: at once
  EXPECT_FALSE(t.Maybe(t0 + 62 * kSec, 9));   // the interval counts from it
  EXPECT_TRUE(t.Maybe(t0 + 71 * kSec, 9));
  EXPECT_EQ(t.trims(), 3u);
}

TEST(HeapTrimTest, IntervalZeroNeverTrims) {
  HeapTrim t(0);
  for (int k = 1; k <= 5; ++k) EXPECT_FALSE(t.Maybe(k * 100 * kSec, static_cast<uint64_t>(k)));
  EXPECT_EQ(t.trims(), 0u);
}

}  // namespace
}  // namespace ctab::dds
