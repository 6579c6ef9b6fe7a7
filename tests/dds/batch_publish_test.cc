// `ctab-build publish --catalogue`: a batch's table published as the next
// version of its cell to a `ctab serve` on loopback (its own domain and
// discovery tag), served, and cached byte for byte; and the refusals of a
// cell or variant the catalogue does not have.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <regex>
#include <thread>

#include "builder/batch/catalogue.h"
#include "runtime/dds/client.h"
#include "tests/dds/test_tables.h"
#include "tests/integration/build_test_util.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ctab::testing::Child;
using ctab::testing::Describe;
using ctab::testing::ReadFileOrDie;
using ctab::testing::RunCtabBuild;
using ctab::testing::RunResult;
using ctab::testing::TempDir;

constexpr char kDomain[] = "173";

TEST(BatchPublish, PublishesTheCatalogueEntryToAServer) {
  testing::UseProcessTag();
  const std::string config = testing::LoopbackConfig();
  TempDir dir;
  ctab::testing::WriteTwoDeltaConfig(dir.File("base.yaml"), 8);
  ctab::testing::WriteFileOrDie(
      dir.File("line.yaml"),
      "cells:\n"
      "  - cell: batchpub\n"
      "    config: base.yaml\n"
      "    variants:\n"
      "      - name: bare\n"
      "      - name: cup\n"
      "        tools: {left: [{center: [0, 0, -0.02], half_extents: [0.03, 0.03, 0.02]}]}\n");
  const std::string out = dir.File("out");
  RunResult batch = RunCtabBuild({"batch", dir.File("line.yaml"), "-o", out}, dir.path());
  ASSERT_TRUE(batch.exited && batch.exit_code == 0) << Describe(batch);
  Result<Catalogue> catalogue = ReadCatalogue(out);
  ASSERT_TRUE(catalogue.ok()) << catalogue.status().ToString();
  Result<const CatalogueEntry*> cup = catalogue->Find("batchpub", "cup");
  ASSERT_TRUE(cup.ok());

  // Refusals, before any DDS: no such variant, no variant among two.
  RunResult none = RunCtabBuild({"publish", "--catalogue", out, "--cell", "batchpub", "--variant",
                                 "nope", "--domain", kDomain, "--config", config},
                                dir.path());
  EXPECT_EQ(none.exit_code, 1) << Describe(none);
  EXPECT_NE(none.err.find("no variant 'nope' (variants: bare, cup)"), std::string::npos)
      << none.err;
  RunResult which = RunCtabBuild({"publish", "--catalogue", out, "--cell", "batchpub", "--domain",
                                  kDomain, "--config", config},
                                 dir.path());
  EXPECT_EQ(which.exit_code, 1) << Describe(which);
  EXPECT_NE(which.err.find("choose one with --variant"), std::string::npos) << which.err;

  const std::string cache = dir.File("cache");
  Child server({std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab", "serve", "--cell", "batchpub",
                "--cache", cache, "--domain", kDomain, "--config", config},
               dir.path());
  Child publisher({ctab::testing::CtabBuildPath(), "publish", "--catalogue", out, "--cell",
                   "batchpub", "--variant", "cup", "--domain", kDomain, "--config", config},
                  dir.path());
  ASSERT_TRUE(publisher.WaitForStderr("version", 30)) << publisher.Stderr();
  std::smatch m;
  const std::string log = publisher.Stderr();
  ASSERT_TRUE(std::regex_search(log, m, std::regex("cell batchpub version ([0-9]+)"))) << log;
  const uint64_t version = std::stoull(m[1]);

  ClientOptions co;
  co.cell = "batchpub";
  co.dds = {std::stoi(kDomain), config};
  auto client = Client::Connect(co);
  ASSERT_TRUE(client.ok()) << client.status().ToString();
  ASSERT_TRUE((*client)->WaitForService(20s).ok());
  double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  uint64_t served = 0;
  for (int i = 0; i < 200 && served != version; ++i) {  // up to ~20 s
    auto r = (*client)->Query(tcp, 2, nullptr, 100ms);
    if (r.ok() && r->status >= 0) served = r->table_version;
    if (served != version) std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(served, version);
  publisher.Signal(SIGTERM);
  EXPECT_EQ(publisher.Wait(20).exit_code, 0);
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(20).exit_code, 0);
  // What the server accepted and cached is the catalogue's table itself.
  char name[64];
  std::snprintf(name, sizeof(name), "batchpub.v%020llu.ctab",
                static_cast<unsigned long long>(version));
  ASSERT_TRUE(fs::exists(fs::path(cache) / name)) << name;
  EXPECT_EQ(ReadFileOrDie((fs::path(cache) / name).string()),
            ReadFileOrDie(out + "/" + cup.value()->file));
}

}  // namespace
}  // namespace ctab::dds
