// The command-line tools as processes: `ctab-build publish` and
// `ctab serve --cache` on loopback, stopped by SIGTERM, and a restarted
// server that serves the cached version without any publisher.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "runtime/dds/client.h"
#include "tests/dds/test_tables.h"

extern char** environ;

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class Process {
 public:
  Process(std::vector<std::string> args, const std::string& log) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Process() {
    if (pid_ > 0) Terminate();
  }
  // SIGTERM, then the exit status (-1 if it did not exit normally).
  int Terminate() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    return Wait();
  }
  int Wait() {
    int st = 0;
    waitpid(pid_, &st, 0);
    pid_ = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  bool running() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

std::string Bin(const char* rel) { return std::string(CTAB_BINARY_DIR) + "/" + rel; }

TEST(CliTest, PublishServeCacheRestart) {
  testing::UseProcessTag();
  const std::string domain = "161";
  const std::string config = testing::LoopbackConfig();
  fs::path dir = fs::temp_directory_path() / ("ctab_dds_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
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
    Process server(serve, (dir / "serve1.log").string());
    Process pub({Bin("builder/tools/ctab-build"), "publish", table, "--cell", "test_cell",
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
    Process server(serve, (dir / "serve2.log").string());
    ASSERT_TRUE((*client)->WaitForService(20s).ok());
    EXPECT_EQ(version_served(), 5u);
    EXPECT_EQ(server.Terminate(), 0);
  }
  // A publisher refuses a file that is not a valid table.
  std::ofstream(table, std::ios::binary) << "not a table";
  Process bad({Bin("builder/tools/ctab-build"), "publish", table, "--cell", "test_cell",
               "--domain", domain, "--config", config},
              (dir / "bad.log").string());
  EXPECT_EQ(bad.Wait(), 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ctab::dds
