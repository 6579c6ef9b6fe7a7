// TableCache: entries survive as written, the newest usable one is loaded,
// damaged or foreign entries are skipped, old entries are pruned.
#include "runtime/dds/table_cache.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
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

// The live version's entry is never pruned, however many newer versions
// are stored; the newest ones are kept beside it.
TEST_F(TableCacheTest, NeverEvictsTheLiveEntry) {
  TableCache cache(dir_.string(), "c1", /*keep=*/2);
  ASSERT_TRUE(cache.Init().ok());
  const std::string b = MakeTable({.cell = "c1", .variant = 1});
  ASSERT_TRUE(cache.Store(1, b.data(), b.size()).ok());
  cache.set_live_version(1);
  for (uint64_t v = 2; v <= 4; ++v) ASSERT_TRUE(cache.Store(v, b.data(), b.size()).ok());
  EXPECT_EQ(cache.Versions(), (std::vector<uint64_t>{1, 4}));
  cache.set_live_version(4);
  ASSERT_TRUE(cache.Store(5, b.data(), b.size()).ok());
  EXPECT_EQ(cache.Versions(), (std::vector<uint64_t>{4, 5}));
  // keep 1: the live entry and the one just stored.
  TableCache one(dir_.string(), "c1", /*keep=*/1);
  one.set_live_version(4);
  ASSERT_TRUE(one.Store(6, b.data(), b.size()).ok());
  EXPECT_EQ(one.Versions(), (std::vector<uint64_t>{4, 6}));
}

// Temporary files of processes that are gone (or of this process: no store
// is running while it starts) are removed; those of running processes and
// of other cells are not.
TEST_F(TableCacheTest, RemovesStaleTempsOnly) {
  TableCache cache(dir_.string(), "c1");
  ASSERT_TRUE(cache.Init().ok());
  pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_GT(dead, 0);
  int st = 0;
  ::waitpid(dead, &st, 0);
  const std::string d = std::to_string(dead);
  const std::vector<std::string> gone = {".tmp.c1." + d + ".7",
                                         ".tmp.c1." + std::to_string(::getpid()) + ".8",
                                         ".tmp.c1.junk"};
  const std::vector<std::string> kept = {".tmp.c1.1.9",  // pid 1 runs
                                         ".tmp.c2." + d + ".7", "c1.v00000000000000000001.ctab"};
  for (const auto& n : gone) std::ofstream(dir_ / n) << "partial";
  for (const auto& n : kept) std::ofstream(dir_ / n) << "x";
  std::vector<std::string> notes;
  cache.RemoveStaleTemps(&notes);
  EXPECT_EQ(notes.size(), gone.size());
  for (const auto& n : gone) EXPECT_FALSE(fs::exists(dir_ / n)) << n;
  for (const auto& n : kept) EXPECT_TRUE(fs::exists(dir_ / n)) << n;
}

// A directory that cannot be written is known before a version arrives.
TEST_F(TableCacheTest, CheckWritableNamesTheProblem) {
  TableCache cache(dir_.string(), "c1");
  ASSERT_TRUE(cache.Init().ok());
  EXPECT_TRUE(cache.CheckWritable().ok());
  TableCache missing((dir_ / "file" / "sub").string(), "c1");
  std::ofstream(dir_ / "file") << "not a directory";
  Status s = missing.CheckWritable();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not writable"), std::string::npos) << s.ToString();
  // Nothing left behind by the probe.
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_NE(e.path().filename().string().rfind(".tmp", 0), 0u) << e.path();
  }
}

}  // namespace
}  // namespace ctab::dds
