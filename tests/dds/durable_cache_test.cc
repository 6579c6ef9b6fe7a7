// Durable versions: a server stores a version before it goes live, says on
// the status topic when it cannot (read-only or full cache) and when it
// starts from an older entry than the newest (damaged entry, unwritable
// cache), removes the temporary files of stores cut short, and a server
// killed the moment a version went live restarts with that version. Each
// test has its own domain id and the per-process discovery tag.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/publisher.h"
#include "runtime/dds/server.h"
#include "runtime/dds/table_cache.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/status_watcher.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::ChildProcess;
using testing::MakeTable;
using testing::StatusWatcher;
using testing::WaitFor;

constexpr auto kDiscovery = 20s;  // generous: a loaded 2-core machine

bool Contains(const char* text, const std::string& part) {
  return std::string(text).find(part) != std::string::npos;
}

// True if a file can be created in dir (the probe is removed again).
bool CanCreateIn(const fs::path& dir) {
  const fs::path probe = dir / "probe";
  std::ofstream f(probe);
  const bool ok = f.good();
  f.close();
  std::error_code ec;
  fs::remove(probe, ec);
  return ok;
}

// Makes a directory read-only: its mode for an unprivileged user, a
// read-only bind mount for root (whom the mode does not stop).
class ReadOnlyDir {
 public:
  explicit ReadOnlyDir(const fs::path& dir) : dir_(dir) {
    if (::geteuid() != 0) {
      moded_ = ::chmod(dir.c_str(), 0555) == 0;
    } else if (::mount(dir.c_str(), dir.c_str(), nullptr, MS_BIND, nullptr) == 0) {
      mounted_ = true;
      ::mount(nullptr, dir.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr);
    }
  }
  ~ReadOnlyDir() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    if (moded_) ::chmod(dir_.c_str(), 0755);
  }
  bool ok() const { return (moded_ || mounted_) && !CanCreateIn(dir_); }

 private:
  fs::path dir_;
  bool moded_ = false, mounted_ = false;
};

// A cache volume that can be filled and freed: a small tmpfs where this
// process may mount one, else a file size limit (RLIMIT_FSIZE, writes past
// it fail with EFBIG) on this process.
class SmallVolume {
 public:
  SmallVolume(const fs::path& dir, size_t bytes) : dir_(dir) {
    const std::string opt = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, opt.c_str()) == 0) {
      mounted_ = true;
      return;
    }
    ::signal(SIGXFSZ, SIG_IGN);
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    rlimit r = saved_;
    r.rlim_cur = bytes;
    limited_ = ::setrlimit(RLIMIT_FSIZE, &r) == 0;
  }
  ~SmallVolume() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    if (limited_) ::setrlimit(RLIMIT_FSIZE, &saved_);
  }
  bool ok() const { return mounted_ || limited_; }
  const char* kind() const { return mounted_ ? "tmpfs" : "RLIMIT_FSIZE"; }
  // Room for more (frees the volume).
  void Grow(size_t bytes) {
    if (mounted_) {
      const std::string opt = "size=" + std::to_string(bytes);
      EXPECT_EQ(::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, opt.c_str()), 0);
    } else if (limited_) {
      rlimit r = saved_;
      r.rlim_cur = bytes;
      EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &r), 0);
    }
  }

 private:
  fs::path dir_;
  bool mounted_ = false, limited_ = false;
  rlimit saved_{};
};

class DurableCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    dds_.config_path = testing::LoopbackConfig();
    dir_ = testing::ScratchDir("ctab_dds_durable");
    cache_ = dir_ / "cache";
    fs::create_directories(cache_);
  }
  void TearDown() override {
    // A mount a failed test left behind (harmless when there is none).
    ::umount2(cache_.c_str(), MNT_DETACH);
    fs::remove_all(dir_);
  }

  std::unique_ptr<Server> StartServer() {
    ServerOptions o;
    o.cell = "test_cell";
    o.cache_dir = cache_.string();
    o.dds = dds_;
    o.log = false;
    auto s = Server::Start(o);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return s.ok() ? std::move(*s) : nullptr;
  }
  // Publishes and waits until the server has it live.
  void PublishLive(TablePublisher* pub, Server* server, uint64_t version,
                   const std::string& bytes) {
    auto published = pub->Publish("test_cell", version, bytes.data(), bytes.size());
    ASSERT_TRUE(published.ok()) << published.status().ToString();
    ASSERT_TRUE(WaitFor([&] { return server->live_version() == version; })) << version;
  }
  // The status sample of server that names its live version `version`.
  ctab_dds_ServerStatus StatusOf(StatusWatcher* w, const Server& server, uint64_t version) {
    ctab_dds_ServerStatus st{};
    EXPECT_TRUE(WaitFor([&] {
      return w->Latest(server.server_id(), &st) && st.has_table && st.live_version == version;
    })) << "no status naming version " << version;
    return st;
  }

  DdsOptions dds_;
  fs::path dir_, cache_;
};

// A read-only cache: the version still goes live, the status says it is
// not stored and why; a restart serves the older stored version and says
// the cache is not writable, so the rollback is not silent.
TEST_F(DurableCacheTest, ReadOnlyCacheReportedAndRestartSaysSo) {
  dds_.domain = 181;
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  StatusWatcher watcher(dds_);
  {
    auto server = StartServer();
    ASSERT_TRUE(server);
    PublishLive(pub->get(), server.get(), 5, MakeTable({.variant = 1}));
    ctab_dds_ServerStatus st = StatusOf(&watcher, *server, 5);
    EXPECT_TRUE(st.live_stored);
    EXPECT_EQ(st.cache_failures, 0u) << st.last_cache_failure;

    ReadOnlyDir ro(cache_);
    if (!ro.ok()) GTEST_SKIP() << "cannot make a directory read-only here";
    PublishLive(pub->get(), server.get(), 7, MakeTable({.variant = 2}));
    st = StatusOf(&watcher, *server, 7);
    EXPECT_FALSE(st.live_stored);
    EXPECT_EQ(st.cache_failures, 1u);
    EXPECT_TRUE(Contains(st.last_cache_failure, "version 7 live but not stored")) << st.last_cache_failure;
    EXPECT_FALSE(server->cache_health().live_stored);
  }
  (*pub).reset();  // no publisher re-delivers version 7 after the restart
  ReadOnlyDir ro(cache_);
  ASSERT_TRUE(ro.ok());
  auto server = StartServer();
  ASSERT_TRUE(server);
  EXPECT_EQ(server->live_version(), 5u);
  ctab_dds_ServerStatus st = StatusOf(&watcher, *server, 5);
  EXPECT_TRUE(st.live_stored);  // version 5 is in the cache
  EXPECT_EQ(st.cache_failures, 1u);
  EXPECT_TRUE(Contains(st.last_cache_failure, "not writable")) << st.last_cache_failure;
  EXPECT_TRUE(Contains(st.last_cache_failure, "serving cached version 5")) << st.last_cache_failure;
}

// A full cache volume: the version goes live unstored and the status says
// why; once there is room again the next version is stored.
TEST_F(DurableCacheTest, FullCacheReportedThenStoredWhenFreed) {
  dds_.domain = 182;
  // One model (grid 16) for all three; sizes from the number of codes.
  const std::string small = MakeTable({.variant = 1, .grid_cells = 16, .fill_codes = 100});
  const std::string big = MakeTable({.variant = 2, .grid_cells = 16, .fill_codes = 40000});
  const std::string big2 = MakeTable({.variant = 3, .grid_cells = 16, .fill_codes = 40001});
  ASSERT_GT(big.size(), 8 * small.size());
  // Room for the small entry, not for the big one.
  SmallVolume volume(cache_, 4 * small.size() + 8192);
  if (!volume.ok()) GTEST_SKIP() << "neither a tmpfs mount nor RLIMIT_FSIZE is available";
  std::printf("cache volume: %s, %zu bytes; tables %zu and %zu bytes\n", volume.kind(),
              4 * small.size() + 8192, small.size(), big.size());
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  StatusWatcher watcher(dds_);
  auto server = StartServer();
  ASSERT_TRUE(server);
  PublishLive(pub->get(), server.get(), 5, small);
  EXPECT_TRUE(StatusOf(&watcher, *server, 5).live_stored);

  PublishLive(pub->get(), server.get(), 7, big);
  ctab_dds_ServerStatus st = StatusOf(&watcher, *server, 7);
  EXPECT_FALSE(st.live_stored);
  EXPECT_EQ(st.cache_failures, 1u);
  EXPECT_TRUE(Contains(st.last_cache_failure, "version 7 live but not stored")) << st.last_cache_failure;
  // Nothing partial is left behind.
  TableCache reader(cache_.string(), "test_cell");
  EXPECT_EQ(reader.Versions(), (std::vector<uint64_t>{5}));
  for (const auto& e : fs::directory_iterator(cache_)) {
    EXPECT_NE(e.path().filename().string().rfind(".tmp", 0), 0u) << e.path();
  }

  volume.Grow(4 * big.size());
  PublishLive(pub->get(), server.get(), 9, big2);
  st = StatusOf(&watcher, *server, 9);
  EXPECT_TRUE(st.live_stored);
  EXPECT_EQ(st.cache_failures, 1u);  // the earlier failure stays counted
  EXPECT_EQ(reader.Versions(), (std::vector<uint64_t>{5, 9}));
}

// A damaged newest entry: the server starts from the older one and its
// status names the skipped entry.
TEST_F(DurableCacheTest, CorruptNewestEntryFallsBackWithStatus) {
  dds_.domain = 183;
  TableCache cache(cache_.string(), "test_cell");
  ASSERT_TRUE(cache.Init().ok());
  const std::string v5 = MakeTable({.variant = 1});
  std::string v7 = MakeTable({.variant = 2});
  ASSERT_TRUE(cache.Store(5, v5.data(), v5.size()).ok());
  ASSERT_TRUE(cache.Store(7, v7.data(), v7.size()).ok());
  {
    std::fstream f(cache.EntryPath(7), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(v7.size() / 2));
    f.put(static_cast<char>(v7[v7.size() / 2] ^ 0x40));
  }
  StatusWatcher watcher(dds_);
  auto server = StartServer();
  ASSERT_TRUE(server);
  EXPECT_EQ(server->live_version(), 5u);
  ctab_dds_ServerStatus st = StatusOf(&watcher, *server, 5);
  EXPECT_TRUE(st.live_stored);
  EXPECT_EQ(st.cache_failures, 1u);
  EXPECT_TRUE(Contains(st.last_cache_failure, cache.EntryPath(7))) << st.last_cache_failure;
  EXPECT_TRUE(Contains(st.last_cache_failure, "serving cached version 5")) << st.last_cache_failure;
}

// Temporary files of stores cut short (their process is gone) are removed
// when a server starts; entries stay.
TEST_F(DurableCacheTest, StaleTempFilesRemovedAtStart) {
  dds_.domain = 184;
  TableCache cache(cache_.string(), "test_cell");
  ASSERT_TRUE(cache.Init().ok());
  const std::string v5 = MakeTable({.variant = 1});
  ASSERT_TRUE(cache.Store(5, v5.data(), v5.size()).ok());
  // A pid that no longer runs: a child that exited and was reaped.
  pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_GT(dead, 0);
  int wst = 0;
  ::waitpid(dead, &wst, 0);
  const fs::path stale = cache_ / (".tmp.test_cell." + std::to_string(dead) + ".42");
  std::ofstream(stale, std::ios::binary) << v5.substr(0, v5.size() / 2);
  ASSERT_TRUE(fs::exists(stale));
  auto server = StartServer();
  ASSERT_TRUE(server);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(server->live_version(), 5u);
  EXPECT_EQ(cache.Versions(), (std::vector<uint64_t>{5}));
}

// `ctab serve` killed (SIGKILL) the moment a reply names a new version:
// the restarted server serves that version, never the one before it.
TEST_F(DurableCacheTest, KillAfterSwapNoRollback) {
  dds_.domain = 185;
  const std::string domain = "185";
  const std::vector<std::string> serve = {std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab",
                                          "serve", "--cell", "test_cell", "--cache",
                                          cache_.string(), "--domain", domain, "--config",
                                          dds_.config_path, "--quiet"};
  ClientOptions co;
  co.cell = "test_cell";
  co.dds = dds_;
  co.deadline = 100ms;
  co.log = false;
  auto client = Client::Connect(co);
  ASSERT_TRUE(client.ok());
  const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  // The first version a server answers with.
  auto first_answer = [&]() -> uint64_t {
    const auto until = std::chrono::steady_clock::now() + kDiscovery;
    while (std::chrono::steady_clock::now() < until) {
      auto r = (*client)->Query(tcp, 2, nullptr);
      if (r.ok() && r->status >= 0) return r->table_version;
    }
    return ~uint64_t{0};
  };
  uint64_t previous = 0;
  // Large versions: storing one (write, fsync, read back) takes
  // milliseconds, a window that a kill right after the swap would hit.
  for (int round = 1; round <= 3; ++round) {
    const uint64_t version = 100 * static_cast<uint64_t>(round);
    ChildProcess server(serve, (dir_ / ("serve" + std::to_string(round) + ".log")).string());
    ASSERT_TRUE(server.running());
    ASSERT_TRUE((*client)->WaitForService(kDiscovery).ok());
    // No publisher yet: what it serves came from its cache.
    if (round > 1) {
      EXPECT_EQ(first_answer(), previous) << "round " << round << ": rolled back";
    }
    auto pub = TablePublisher::Create(dds_);
    ASSERT_TRUE(pub.ok());
    const std::string bytes =
        MakeTable({.variant = round, .grid_cells = 16, .fill_codes = 300000u + round});
    auto published = (*pub)->Publish("test_cell", version, bytes.data(), bytes.size());
    ASSERT_TRUE(published.ok()) << published.status().ToString();
    bool live = false;
    const auto until = std::chrono::steady_clock::now() + kDiscovery;
    while (!live && std::chrono::steady_clock::now() < until) {
      auto r = (*client)->Query(tcp, 2, nullptr);
      live = r.ok() && r->status >= 0 && r->table_version == version;
    }
    ASSERT_TRUE(live) << "version " << version << " never answered";
    server.Kill();
    // What a restart loads.
    TableCache cache(cache_.string(), "test_cell");
    auto newest = cache.LoadNewest(nullptr);
    ASSERT_TRUE(newest.ok()) << newest.status().ToString();
    EXPECT_EQ((*newest)->version, version) << "round " << round << ": " << bytes.size() << " bytes";
    previous = version;
  }
}

}  // namespace
}  // namespace ctab::dds
