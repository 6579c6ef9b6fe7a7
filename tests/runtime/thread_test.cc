// ctab_query, ctab_query_batch and ctab_query_motion on one shared table
// from many threads give the single-threaded answers (run under TSan in a
// sanitizer build to also catch data races).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "common/format/table_writer.h"
#include "ctab/ctab.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

TEST(ThreadTest, ManyThreadsOneTable) {
  SyntheticTable s = MakeSyntheticTable(3, {8, 4, 8},
                                        {{0, 1, Layout::k4D, {2, 5}, false, true},
                                         {0, 2, Layout::k5D, {5, 0}, true, true},
                                         {1, 2, Layout::k6D, {2, 5}, false, true}},
                                        9);
  const std::string bytes = *SerializeTable(s.content);
  ctab_table* t = nullptr;
  ASSERT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &t), 0);
  constexpr int kQueries = 20000;
  SplitMix rng(1);
  std::vector<double> tcp(kQueries * 9);
  for (int i = 0; i < kQueries; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int a = 0; a < 3; ++a) {
        const AxisGrid g = GridOf(s.content, r, a);
        tcp[9 * i + 3 * r + a] = g.min + (g.max - g.min) * rng.Uniform();
      }
    }
  }
  std::vector<int> want(kQueries);
  std::vector<uint64_t> want_mask(kQueries), want_motion(kQueries);
  for (int i = 0; i < kQueries; ++i) {
    want[i] = ctab_query(t, &tcp[9 * i], &want_mask[i]);
    ASSERT_EQ(want_mask[i], ReferenceMask(s, &tcp[9 * i]));
    ctab_query_motion(t, &tcp[9 * i], &tcp[9 * ((i + 1) % kQueries)], &want_motion[i]);
  }
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int th = 0; th < 8; ++th) {
    threads.emplace_back([&, th] {
      std::vector<int> res(kQueries);
      std::vector<uint64_t> masks(kQueries);
      for (int rep = 0; rep < 3; ++rep) {
        for (int k = 0; k < kQueries; ++k) {
          const int i = (k * 7919 + th * 131) % kQueries;  // different orders per thread
          uint64_t m;
          if (ctab_query(t, &tcp[9 * i], &m) != want[i] || m != want_mask[i]) ++mismatches;
          if (k % 8 == 0) {
            ctab_query_motion(t, &tcp[9 * i], &tcp[9 * ((i + 1) % kQueries)], &m);
            if (m != want_motion[i]) ++mismatches;
          }
        }
        ctab_query_batch(t, kQueries, tcp.data(), res.data(), masks.data());
        for (int i = 0; i < kQueries; ++i) {
          if (res[i] != want[i] || masks[i] != want_mask[i]) ++mismatches;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
  ctab_close(t);
}

}  // namespace
}  // namespace ctab::testing
