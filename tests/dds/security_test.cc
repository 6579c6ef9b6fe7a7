// DDS Security on loopback (configs/dds-secure.xml with a PKI made by
// ci/make-dds-pki): `ctab serve` and `ctab-build publish` as processes with
// their identities, this process as a client, and dds_intruder processes
// without credentials (configs/dds-loopback.xml) or with another role's.
// Each test on its own domain, with this process's discovery tag.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/reference_table.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Bin;
using testing::ChildProcess;
using testing::ReadFile;
using testing::Reference;
using testing::TestTableSpec;

constexpr auto kDiscovery = 20s;  // handshakes on a loaded 2-core machine

std::string SecureConfig() { return std::string(CTAB_SOURCE_DIR) + "/configs/dds-secure.xml"; }

// The PKI, made once per process; this process is a client.
const fs::path& Pki() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("ctab_dds_pki_" + std::to_string(::getpid()));
    fs::remove_all(d);
    const std::string cmd = std::string(CTAB_SOURCE_DIR) + "/ci/make-dds-pki '" + d.string() +
                            "' > '" + d.string() + ".log' 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    ::setenv("CTAB_PKI", d.c_str(), 1);
    ::setenv("CTAB_DDS_IDENTITY", "client", 1);
    return d;
  }();
  return dir;
}

std::vector<std::string> As(const std::string& role) {
  return {"CTAB_PKI=" + Pki().string(), "CTAB_DDS_IDENTITY=" + role};
}

class SecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    Pki();
    static const std::map<std::string, int> kDomains = {
        {"SecuredRoundTripAndVersion", 211},
        {"NoCredentialsOrWrongRoleChangesNothing", 212},
        {"RogueReplyWriterWithoutCredentialsHasNoEffect", 213},
        {"EncryptedRoundTrip", 218},
    };
    domain_ = testing::TestDomain(kDomains);
    ASSERT_GE(domain_, 0);
    dir_ = testing::ScratchDir("ctab_dds_sec");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteTable(const std::string& name, const std::string& bytes) {
    std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  std::string Log(const std::string& name) const { return (dir_ / name).string(); }
  std::string Domain() const { return std::to_string(domain_); }

  std::unique_ptr<ChildProcess> Serve(const std::string& table,
                                      const std::string& governance = "governance") {
    std::vector<std::string> env = As("server");
    env.push_back("CTAB_DDS_GOVERNANCE=" + governance);
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{Bin("runtime/tools/ctab"), "serve", "--cell", "test_cell",
                                 "--table", table, "--domain", Domain(), "--config",
                                 SecureConfig()},
        Log("serve.log"), env);
  }
  std::unique_ptr<Client> Connect() {
    ClientOptions o;
    o.cell = "test_cell";
    o.dds = {domain_, SecureConfig()};
    o.deadline = 2s;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return nullptr;
    Status s = (*c)->WaitForService(kDiscovery);
    EXPECT_TRUE(s.ok()) << s.ToString() << "\n" << ReadFile(Log("serve.log"));
    return s.ok() ? std::move(*c) : nullptr;
  }
  // dds_intruder on this test's domain; its exit status.
  int Intruder(const std::vector<std::string>& args, const std::string& config,
               const std::vector<std::string>& env, const std::string& log) {
    std::vector<std::string> a = {Bin("tests/dds/dds_intruder"), Domain(), config, "test_cell"};
    a.insert(a.end(), args.begin(), args.end());
    ChildProcess p(a, Log(log), env);
    return p.Wait();
  }

  int domain_ = 0;
  fs::path dir_;
};

// Every query of `points` answered as `ref` answers it, from `version`.
void ExpectAnswers(Client& c, const Reference& ref, const std::vector<std::vector<double>>& points,
                   uint64_t version) {
  int wrong = 0, unanswered = 0;
  for (const auto& tcp : points) {
    auto r = c.Query(tcp.data(), 2, nullptr);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (r->status == CTAB_DDS_UNKNOWN) {
      ++unanswered;
      continue;
    }
    uint64_t pairs = 0;
    const int want = ref.Query(tcp.data(), &pairs);
    if (r->status != want || r->pairs != pairs || r->table_version != version) ++wrong;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(unanswered, 0);
}

std::vector<std::vector<double>> Points(const TestTableSpec& spec, int random) {
  std::vector<std::vector<double>> p;
  for (uint32_t y = 0; y < 4; ++y) {
    for (uint32_t z = 0; z < 4; ++z) {
      p.push_back(testing::CellCentre(spec, {3, y, z, 0, y, z}));  // colliding in variant 0
      p.push_back(testing::CellCentre(spec, {3, y, z, 0, y, (z + 1) % 4}));  // in variant 1
    }
  }
  uint64_t seed = 11;
  for (int i = 0; i < random; ++i) p.push_back(testing::RandomTcp(2, &seed));
  return p;
}

TEST_F(SecurityTest, SecuredRoundTripAndVersion) {
  const TestTableSpec v0{.variant = 0}, v1{.variant = 1};
  const std::string b0 = testing::MakeTable(v0), b1 = testing::MakeTable(v1);
  Reference ref0(b0), ref1(b1);
  auto server = Serve(WriteTable("v0.ctab", b0));
  auto client = Connect();
  ASSERT_TRUE(client);
  ExpectAnswers(*client, ref0, Points(v0, 200), 0);

  // The publisher's identity may publish: the version goes live.
  ChildProcess pub({Bin("builder/tools/ctab-build"), "publish", WriteTable("v1.ctab", b1),
                    "--cell", "test_cell", "--version", "7", "--domain", Domain(), "--config",
                    SecureConfig()},
                   Log("publish.log"), As("publisher"));
  const double tcp[6] = {0, 0, -0.7, 0, 0, -0.7};
  uint64_t live = 0;
  for (int i = 0; i < 200 && live != 7; ++i) {
    auto r = client->Query(tcp, 2, nullptr);
    if (r.ok() && r->status >= 0) live = r->table_version;
    if (live != 7) std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(live, 7u) << ReadFile(Log("serve.log")) << ReadFile(Log("publish.log"));
  ExpectAnswers(*client, ref1, Points(v1, 200), 7);
  EXPECT_EQ(client->disagreements(), 0u);
  EXPECT_EQ(pub.Terminate(), 0) << ReadFile(Log("publish.log"));
  EXPECT_EQ(server->Terminate(), 0) << ReadFile(Log("serve.log"));
  // The permissions let the server make the client's routed writer (a
  // refused one would only be counted, its replies broadcast).
  std::smatch m;
  const std::string log = ReadFile(Log("serve.log"));
  const std::regex stop_line("([0-9]+) routed reply writers created \\(([0-9]+) failed");
  ASSERT_TRUE(std::regex_search(log, m, stop_line)) << log;
  EXPECT_GE(std::stoi(m[1].str()), 1) << log;
  EXPECT_EQ(m[2].str(), "0") << log;
}

TEST_F(SecurityTest, NoCredentialsOrWrongRoleChangesNothing) {
  const TestTableSpec v0{.variant = 0}, v1{.variant = 1};
  const std::string b0 = testing::MakeTable(v0);
  Reference ref0(b0);
  auto server = Serve(WriteTable("v0.ctab", b0));
  auto client = Connect();
  ASSERT_TRUE(client);
  const std::string v1_path = WriteTable("v1.ctab", testing::MakeTable(v1));
  const std::string plain = testing::LoopbackConfig();

  // No identity: no answer to any probe, and a version it publishes
  // reaches no server.
  EXPECT_EQ(Intruder({"query", "3"}, plain, {}, "anon_query.log"), 3)
      << ReadFile(Log("anon_query.log"));
  EXPECT_EQ(Intruder({"publish", v1_path, "9", "3"}, plain, {}, "anon_publish.log"), 0)
      << ReadFile(Log("anon_publish.log"));
  EXPECT_NE(ReadFile(Log("anon_publish.log")).find("0 readers matched at the end"),
            std::string::npos)
      << ReadFile(Log("anon_publish.log"));

  // A client's identity may neither publish a version nor write replies
  // (its permissions deny creating those writers), and a publisher's may
  // not query.
  EXPECT_EQ(Intruder({"publish", v1_path, "10", "1"}, SecureConfig(), As("client"),
                     "client_publish.log"),
            1)
      << ReadFile(Log("client_publish.log"));
  EXPECT_EQ(Intruder({"replies", std::to_string(client->client_id()), "0", "1"}, SecureConfig(),
                     As("client"), "client_replies.log"),
            1)
      << ReadFile(Log("client_replies.log"));
  EXPECT_EQ(Intruder({"query", "2"}, SecureConfig(), As("publisher"), "publisher_query.log"), 1)
      << ReadFile(Log("publisher_query.log"));
  // The server's own identity is not a publisher's either.
  EXPECT_EQ(Intruder({"publish", v1_path, "11", "1"}, SecureConfig(), As("server"),
                     "server_publish.log"),
            1)
      << ReadFile(Log("server_publish.log"));

  // Still version 0, and still the right answers.
  ExpectAnswers(*client, ref0, Points(v0, 100), 0);
  EXPECT_EQ(server->Terminate(), 0);
  const std::string log = ReadFile(Log("serve.log"));
  EXPECT_EQ(log.find("version 9"), std::string::npos) << log;
  EXPECT_EQ(log.find("version 10"), std::string::npos) << log;
}

TEST_F(SecurityTest, RogueReplyWriterWithoutCredentialsHasNoEffect) {
  const TestTableSpec v0{.variant = 0};
  const std::string b0 = testing::MakeTable(v0);
  Reference ref0(b0);
  auto server = Serve(WriteTable("v0.ctab", b0));
  auto client = Connect();
  ASSERT_TRUE(client);
  // The rogue knows the victim's id and answers each of its queries with
  // `free` at once, for the whole run (if it can read them).
  std::vector<std::string> rogue = {Bin("tests/dds/dds_intruder"), Domain(),
                                    testing::LoopbackConfig(), "test_cell", "replies",
                                    std::to_string(client->client_id()), "0", "6"};
  ChildProcess p(rogue, Log("rogue.log"));
  std::this_thread::sleep_for(1s);  // its writer is up and writing
  const auto points = Points(v0, 0);  // 32 points, half colliding
  for (int round = 0; round < 10; ++round) ExpectAnswers(*client, ref0, points, 0);
  EXPECT_EQ(client->disagreements(), 0u);
  EXPECT_EQ(client->late_disagreements(), 0u);
  EXPECT_EQ(p.Wait(), 0) << ReadFile(Log("rogue.log"));
  // It saw no query and nobody listened.
  EXPECT_NE(ReadFile(Log("rogue.log")).find("saw 0 of the victim's queries"), std::string::npos)
      << ReadFile(Log("rogue.log"));
  EXPECT_NE(ReadFile(Log("rogue.log")).find(", 0 readers matched"), std::string::npos)
      << ReadFile(Log("rogue.log"));
  EXPECT_EQ(server->Terminate(), 0);
}

// Queries, replies, versions and status encrypted (governance-encrypt):
// the same answers. A participant on the default governance does not
// match (every participant of a domain needs the same governance).
TEST_F(SecurityTest, EncryptedRoundTrip) {
  const TestTableSpec v0{.variant = 0};
  const std::string b0 = testing::MakeTable(v0);
  Reference ref0(b0);
  auto server = Serve(WriteTable("v0.ctab", b0), "governance-encrypt");
  // This process's participant on this domain reads the governance when
  // the domain is created, i.e. at Connect.
  ::setenv("CTAB_DDS_GOVERNANCE", "governance-encrypt", 1);
  auto client = Connect();
  ::unsetenv("CTAB_DDS_GOVERNANCE");
  ASSERT_TRUE(client);
  ExpectAnswers(*client, ref0, Points(v0, 200), 0);
  std::vector<std::string> env = As("client");
  env.push_back("CTAB_DDS_GOVERNANCE=governance");
  EXPECT_EQ(Intruder({"query", "3"}, SecureConfig(), env, "other_governance.log"), 3)
      << ReadFile(Log("other_governance.log"));
  EXPECT_EQ(server->Terminate(), 0);
}

}  // namespace
}  // namespace ctab::dds
