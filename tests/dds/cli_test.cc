// The command-line tools as processes: `ctab-build publish` and
// `ctab serve --cache` on loopback, stopped by SIGTERM, and a restarted
// server that serves the cached version without any publisher.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "runtime/dds/client.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Bin;
using testing::ChildProcess;

TEST(CliTest, PublishServeCacheRestart) {
  testing::UseProcessTag();
  const std::string domain = "161";
  const std::string config = testing::LoopbackConfig();
  const fs::path dir = testing::ScratchDir("ctab_dds_cli", /*per_test=*/false);
  const std::string table = (dir / "t.ctab").string();
  std::ofstream(table, std::ios::binary) << testing::MakeTable({.variant = 2});
  const std::string cache = (dir / "cache").string();
  const std::vector<std::string> serve = {Bin("runtime/tools/ctab"), "serve", "--cell", "test_cell",
                                          "--cache", cache, "--domain", domain, "--config", config};

  ClientOptions co;
  co.cell = "test_cell";
  co.dds = {std::stoi(domain), config};
  auto client = Client::Connect(co);
  ASSERT_TRUE(client.ok());
  double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  auto version_served = [&]() -> uint64_t {
    for (int i = 0; i < 200; ++i) {  // up to ~20 s
      auto r = (*client)->Query(tcp, 2, nullptr, 100ms);
      if (r.ok() && r->status >= 0) return r->table_version;
      std::this_thread::sleep_for(100ms);
    }
    return 0;
  };
  {
    ChildProcess server(serve, (dir / "serve1.log").string());
    ChildProcess pub({Bin("builder/tools/ctab-build"), "publish", table, "--cell", "test_cell",
                 "--version", "5", "--domain", domain, "--config", config},
                (dir / "publish.log").string());
    ASSERT_TRUE(server.running() && pub.running());
    ASSERT_TRUE((*client)->WaitForService(20s).ok());
    EXPECT_EQ(version_served(), 5u);
    EXPECT_EQ(pub.Terminate(), 0);     // SIGTERM: clean exit
    EXPECT_EQ(server.Terminate(), 0);
  }
  ASSERT_TRUE(fs::exists(fs::path(cache) / "test_cell.v00000000000000000005.ctab"));
  {
    // No publisher now: the restarted server serves version 5 from its cache.
    ChildProcess server(serve, (dir / "serve2.log").string());
    ASSERT_TRUE((*client)->WaitForService(20s).ok());
    EXPECT_EQ(version_served(), 5u);
    EXPECT_EQ(server.Terminate(), 0);
  }
  // A publisher refuses a file that is not a valid table.
  std::ofstream(table, std::ios::binary) << "not a table";
  ChildProcess bad({Bin("builder/tools/ctab-build"), "publish", table, "--cell", "test_cell",
               "--domain", domain, "--config", config},
              (dir / "bad.log").string());
  EXPECT_EQ(bad.Wait(), 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ctab::dds
