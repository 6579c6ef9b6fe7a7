// LiveTable: readers always see a whole, not-yet-released table while a
// writer swaps continuously, and a release is deferred while a reader
// holds the old table.
#include "runtime/dds/live_table.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

std::unique_ptr<LoadedTable> Load(const std::string& bytes, uint64_t version) {
  ctab_table* t = nullptr;
  EXPECT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &t), 0);
  return MakeLoadedTable(t, version, bytes.size());
}

TEST(LiveTableTest, SwapsUnderConcurrentReaders) {
  const std::string a = testing::MakeTable({.cell = "c", .variant = 0});
  const std::string b = testing::MakeTable({.cell = "c", .variant = 1});
  uint64_t hash_a = Load(a, 0)->content_hash, hash_b = Load(b, 0)->content_hash;
  ASSERT_NE(hash_a, hash_b);
  LiveTable live;
  live.Swap(Load(a, 0));
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> bad{0}, reads{0};
  const int kReaders = 3;
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r) {
    readers.emplace_back([&, r] {
      uint64_t state = r;
      while (!stop.load()) {
        const LoadedTable* lt = live.Acquire(r);
        // Even versions carry table a, odd ones b: a torn or freed table
        // would break this pairing or crash.
        uint64_t expect = lt->version % 2 == 0 ? hash_a : hash_b;
        if (lt->content_hash != expect || ctab_content_hash(lt->table) != expect) ++bad;
        std::vector<double> tcp = testing::RandomTcp(2, &state);
        uint64_t pairs;
        if (ctab_query(lt->table, tcp.data(), &pairs) < 0) ++bad;
        live.Release(r);
        ++reads;
      }
    });
  }
  // Swap only once every reader runs, and keep swapping while they read.
  while (reads.load() < 1000) std::this_thread::yield();
  for (uint64_t v = 1; v <= 300; ++v) live.Swap(Load(v % 2 == 0 ? a : b, v));
  const uint64_t reads_at_end = reads.load();
  while (reads.load() < reads_at_end + 1000) std::this_thread::yield();
  stop = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(bad.load(), 0u);
  EXPECT_GT(reads.load(), 0u);
  EXPECT_EQ(live.Current()->version, 300u);
}

TEST(LiveTableTest, ReleaseWaitsForReader) {
  const std::string a = testing::MakeTable({.cell = "c", .variant = 0});
  LiveTable live;
  live.Swap(Load(a, 1));
  const LoadedTable* held = live.Acquire(0);
  ASSERT_EQ(held->version, 1u);
  std::atomic<bool> swapped{false};
  std::thread writer([&] {
    live.Swap(Load(a, 2));
    swapped = true;
  });
  // The writer cannot finish while slot 0 holds version 1.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(swapped.load());
  EXPECT_EQ(held->version, 1u);  // still valid memory
  live.Release(0);
  writer.join();
  EXPECT_TRUE(swapped.load());
  EXPECT_EQ(live.deferred_releases(), 1u);
  const LoadedTable* now = live.Acquire(1);
  EXPECT_EQ(now->version, 2u);
  live.Release(1);
}

}  // namespace
}  // namespace ctab::dds
