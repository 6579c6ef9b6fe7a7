// TableCache: entries survive as written, the newest usable one is loaded,
// damaged or foreign entries are skipped, old entries are pruned.
#include "runtime/dds/table_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using testing::MakeTable;

class TableCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ctab_cache_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TableCacheTest, LoadsNewestAndPrunes) {
  TableCache cache(dir_.string(), "c1", /*keep=*/2);
  ASSERT_TRUE(cache.Init().ok());
  std::vector<std::string> notes;
  EXPECT_FALSE(cache.LoadNewest(&notes).ok());  // empty
  for (int v = 1; v <= 4; ++v) {
    std::string b = MakeTable({.cell = "c1", .variant = v});
    ASSERT_TRUE(cache.Store(static_cast<uint64_t>(v) * 100, b.data(), b.size()).ok());
  }
  EXPECT_EQ(cache.Versions(), (std::vector<uint64_t>{300, 400}));
  auto lt = cache.LoadNewest(&notes);
  ASSERT_TRUE(lt.ok()) << lt.status().ToString();
  EXPECT_EQ((*lt)->version, 400u);
  std::string b4 = MakeTable({.cell = "c1", .variant = 4});
  ctab_table* t = nullptr;
  ASSERT_EQ(ctab_open_memory(b4.data(), b4.size(), &t), 0);
  EXPECT_EQ((*lt)->content_hash, ctab_content_hash(t));
  ctab_close(t);
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().rfind(".tmp", 0), std::string::npos) << e.path();
  }
}

TEST_F(TableCacheTest, SkipsDamagedAndForeignEntries) {
  TableCache cache(dir_.string(), "c1", 5);
  ASSERT_TRUE(cache.Init().ok());
  std::string good = MakeTable({.cell = "c1", .variant = 1});
  ASSERT_TRUE(cache.Store(5, good.data(), good.size()).ok());
  // Newer entry damaged on disk.
  std::string bad = MakeTable({.cell = "c1", .variant = 2});
  bad[bad.size() / 2] ^= 1;
  ASSERT_TRUE(cache.Store(7, bad.data(), bad.size()).ok());
  // Even newer entry under this cell's name but holding another cell's table.
  std::string foreign = MakeTable({.cell = "c9", .variant = 3});
  ASSERT_TRUE(cache.Store(9, foreign.data(), foreign.size()).ok());
  std::vector<std::string> notes;
  auto lt = cache.LoadNewest(&notes);
  ASSERT_TRUE(lt.ok());
  EXPECT_EQ((*lt)->version, 5u);
  EXPECT_EQ(notes.size(), 2u);
}

// The server's checks reach cache entries: one larger than the limit is
// skipped before it is opened, one the check refuses (another model) is
// skipped with the check's reason, and the older good entry loads.
TEST_F(TableCacheTest, SkipsEntriesOverTheLimitOrRefusedByTheCheck) {
  TableCache cache(dir_.string(), "c1", 5);
  ASSERT_TRUE(cache.Init().ok());
  const std::string good = MakeTable({.cell = "c1", .variant = 1});
  ASSERT_TRUE(cache.Store(5, good.data(), good.size()).ok());
  const std::string other = MakeTable({.cell = "c1", .variant = 2, .config_hash = 99});
  ASSERT_TRUE(cache.Store(7, other.data(), other.size()).ok());
  const std::string big = MakeTable({.cell = "c1", .variant = 3, .grid_cells = 8, .fill_codes = 4000});
  ASSERT_TRUE(cache.Store(9, big.data(), big.size()).ok());
  cache.set_max_entry_bytes(good.size() + 64);
  std::vector<std::string> notes;
  auto lt = cache.LoadNewest(&notes, [](const LoadedTable& t) {
    return t.config_hash == 99 ? std::string("another model") : std::string();
  });
  ASSERT_TRUE(lt.ok()) << lt.status().ToString();
  EXPECT_EQ((*lt)->version, 5u);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("more than the limit"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("another model"), std::string::npos) << notes[1];
}

}  // namespace
}  // namespace ctab::dds
