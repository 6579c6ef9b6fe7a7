// `ctab serve --trust` as a process on loopback: a signed version goes
// live; unsigned, forged, unknown-key, replayed, moved and wrong-model
// versions are refused with the reason on the status topic while the old
// table keeps answering; a model change signed as one is accepted; a key
// rotation (two keys in the trust directory) works; the cached version
// comes back after a restart only with its signature. Without --trust the
// server warns and takes unsigned versions as before.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/trust/sign_verify.h"
#include "ctab/ctab.h"
#include "ctab_dds.h"
#include "runtime/dds/client.h"
#include "runtime/dds/publisher.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/reference_table.h"
#include "tests/dds/status_watcher.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Bin;
using testing::ChildProcess;
using testing::MakeTable;
using testing::Reference;
using testing::StatusWatcher;
using testing::WaitFor;

constexpr auto kDiscovery = 20s;
constexpr auto kReply = 5s;
const double kCollide[6] = {0.39, 0.1, -0.6, -0.39, 0.1, -0.6};
const double kFree[6] = {-0.39, 0.1, -0.6, 0.39, 0.1, -0.6};

class TrustServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    dds_.domain = testing::TestName() == "SignedOnlyWhileOldServes" ? 177 : 178;
    dds_.config_path = testing::LoopbackConfig();
    dir_ = testing::ScratchDir("ctab_dds_trust");
    fs::create_directories(dir_ / "trusted");
    auto a = trust::GenerateKey("old key"), b = trust::GenerateKey("new key"),
         r = trust::GenerateKey("rogue");
    ASSERT_TRUE(a.ok() && b.ok() && r.ok());
    old_key_ = *a;
    new_key_ = *b;
    rogue_ = *r;
    ASSERT_TRUE(trust::WriteKeyPair(old_key_, (dir_ / "trusted" / "old").string(), false).ok());
    ASSERT_TRUE(trust::WriteKeyPair(new_key_, (dir_ / "trusted" / "new").string(), false).ok());
    // The private keys do not belong in a trust directory: only .pub is read.
    fs::remove(dir_ / "trusted" / "old");
    fs::remove(dir_ / "trusted" / "new");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> Serve(bool with_trust) const {
    std::vector<std::string> a = {Bin("runtime/tools/ctab"), "serve", "--cell", "test_cell",
                                  "--cache", (dir_ / "cache").string(), "--domain",
                                  std::to_string(dds_.domain), "--config", dds_.config_path};
    if (with_trust) {
      a.push_back("--trust");
      a.push_back((dir_ / "trusted").string());
    }
    return a;
  }
  static std::string Sign(const std::string& bytes, const std::string& cell, uint64_t version,
                          const trust::SecretKey& key, bool model_change = false) {
    auto s = trust::SignTable(key, bytes.data(), bytes.size(), cell, version,
                              Reference(bytes).config_hash(), model_change);
    EXPECT_TRUE(s.ok());
    return trust::FormatSignature(*s);
  }
  std::unique_ptr<Client> Connect() {
    ClientOptions o;
    o.cell = "test_cell";
    o.dds = dds_;
    auto c = Client::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (!c.ok()) return nullptr;
    EXPECT_TRUE((*c)->WaitForService(kDiscovery).ok());
    return std::move(*c);
  }
  // Both answers of the live table, through the server, name `version`.
  static void ExpectServes(Client* client, uint64_t version, const Reference& ref) {
    // A colliding and a free TCP of this table (the test tables shift robot
    // b's colliding z cell by their variant), so both kinds of answer are
    // compared.
    const testing::TestTableSpec spec;
    const uint32_t n = spec.grid_cells;
    std::vector<double> collide;
    uint64_t mask = 0;
    for (uint32_t zb = 0; zb < n && collide.empty(); ++zb) {
      std::vector<double> tcp = testing::CellCentre(spec, {n - 1, 1, 1, 0, 1, zb});
      if (ref.Query(tcp.data(), &mask) == CTAB_COLLISION) collide = tcp;
    }
    ASSERT_FALSE(collide.empty()) << "no colliding TCP: only free answers would be compared";
    ASSERT_EQ(ref.Query(kFree, &mask), CTAB_FREE);
    for (const double* tcp : {static_cast<const double*>(collide.data()), kFree}) {
      auto r = client->Query(tcp, 2, nullptr, kReply);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      uint64_t pairs = 0;
      EXPECT_EQ(r->status, ref.Query(tcp, &pairs));
      EXPECT_EQ(r->pairs, pairs);
      EXPECT_EQ(r->table_version, version);
      EXPECT_EQ(r->table_hash, ref.hash());
    }
  }
  static std::string ReadLog(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  DdsOptions dds_;
  fs::path dir_;
  trust::SecretKey old_key_, new_key_, rogue_;
};

TEST_F(TrustServiceTest, SignedOnlyWhileOldServes) {
  const std::string good = MakeTable({.variant = 1, .config_hash = 7});
  const std::string next = MakeTable({.variant = 2, .config_hash = 7});
  const std::string other_model = MakeTable({.variant = 3, .config_hash = 8});
  const Reference good_ref(good), other_ref(other_model);
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  ASSERT_TRUE((*pub)->Publish("test_cell", 5, good.data(), good.size(), false,
                              Sign(good, "test_cell", 5, old_key_)).ok());
  auto server = std::make_unique<ChildProcess>(Serve(true), (dir_ / "serve1.log").string());
  ASSERT_TRUE(server->running());
  auto client = Connect();
  ASSERT_TRUE(client);
  StatusWatcher watcher(dds_);
  // The newest status of any server of the cell (one server per test domain).
  auto status = [&](ctab_dds_ServerStatus* out) { return watcher.LatestOfCell("test_cell", out); };
  ctab_dds_ServerStatus st;
  ASSERT_TRUE(WaitFor([&] { return status(&st) && st.live_version == 5; }))
      << ReadLog(dir_ / "serve1.log");
  ExpectServes(client.get(), 5, good_ref);

  std::string forged = Sign(next, "test_cell", 6, old_key_);
  const size_t p = forged.find("\nsignature ") + 11;
  forged[p] = forged[p] == 'f' ? 'e' : 'f';
  struct Bad {
    const char* name;
    const std::string* bytes;
    uint64_t version;
    std::string signature;
    const char* reason;
  } bads[] = {
      {"unsigned", &next, 6, "", "unsigned"},
      {"forged", &next, 6, forged, "does not verify"},
      {"unknown_key", &next, 7, Sign(next, "test_cell", 7, rogue_), "unknown key"},
      // The table of version 5, with its genuine signature, re-sent as 9.
      {"replayed", &good, 9, Sign(good, "test_cell", 5, old_key_), "signed for version 5, not 9"},
      {"moved", &next, 10, Sign(next, "line2", 10, old_key_), "signed for cell 'line2'"},
      {"wrong_model", &other_model, 11, Sign(other_model, "test_cell", 11, old_key_),
       "not signed as a model change"},
  };
  uint64_t rejected = 0;
  for (const Bad& b : bads) {
    SCOPED_TRACE(b.name);
    ASSERT_TRUE((*pub)->Publish("test_cell", b.version, b.bytes->data(), b.bytes->size(), false,
                                b.signature).ok());
    ++rejected;
    ASSERT_TRUE(WaitFor([&] { return status(&st) && st.versions_rejected == rejected; }))
        << ReadLog(dir_ / "serve1.log");
    EXPECT_NE(std::string(st.last_rejection).find(b.reason), std::string::npos)
        << st.last_rejection;
    EXPECT_EQ(st.rejected_version, b.version);
    EXPECT_EQ(st.live_version, 5u);
    ExpectServes(client.get(), 5, good_ref);
  }
  // The refusals are in the log too.
  const std::string log = ReadLog(dir_ / "serve1.log");
  for (const Bad& b : bads) EXPECT_NE(log.find(b.reason), std::string::npos) << b.name;

  // Rotation: the new key's signature as a model change is accepted.
  ASSERT_TRUE((*pub)->Publish("test_cell", 12, other_model.data(), other_model.size(), false,
                              Sign(other_model, "test_cell", 12, new_key_, true)).ok());
  ASSERT_TRUE(WaitFor([&] { return status(&st) && st.live_version == 12; }))
      << ReadLog(dir_ / "serve1.log");
  EXPECT_EQ(st.versions_rejected, rejected);
  ExpectServes(client.get(), 12, other_ref);
  EXPECT_TRUE(fs::exists(dir_ / "cache" / "test_cell.v00000000000000000012.ctab.sig"));
  // Now the old model is the other one: the old model's table needs a
  // model change signature to come back.
  ASSERT_TRUE((*pub)->Publish("test_cell", 13, next.data(), next.size(), false,
                              Sign(next, "test_cell", 13, new_key_)).ok());
  ++rejected;
  ASSERT_TRUE(WaitFor([&] { return status(&st) && st.versions_rejected == rejected; }));
  EXPECT_NE(std::string(st.last_rejection).find("config hash"), std::string::npos)
      << st.last_rejection;
  ExpectServes(client.get(), 12, other_ref);
  EXPECT_EQ(server->Terminate(), 0);

  // Restarted without a publisher: version 12 from the cache, with its
  // signature checked again.
  pub->reset();
  server = std::make_unique<ChildProcess>(Serve(true), (dir_ / "serve2.log").string());
  ASSERT_TRUE(WaitFor([&] {
    auto r = client->Query(kCollide, 2, nullptr, 200ms);
    return r.ok() && r->status >= 0 && r->table_version == 12;
  })) << ReadLog(dir_ / "serve2.log");
  ExpectServes(client.get(), 12, other_ref);
  EXPECT_EQ(server->Terminate(), 0);
  EXPECT_NE(ReadLog(dir_ / "serve2.log").find("signed by key " + trust::KeyIdHex(new_key_.pub.id)),
            std::string::npos);

  // The signature beside entry 12 damaged: the entry is refused at start
  // and the older signed entry (version 5, old key) serves.
  {
    std::ofstream sig(dir_ / "cache" / "test_cell.v00000000000000000012.ctab.sig",
                      std::ios::binary | std::ios::app);
    sig << "junk\n";
  }
  server = std::make_unique<ChildProcess>(Serve(true), (dir_ / "serve3.log").string());
  ASSERT_TRUE(WaitFor([&] {
    auto r = client->Query(kCollide, 2, nullptr, 200ms);
    return r.ok() && r->status >= 0 && r->table_version == 5;
  })) << ReadLog(dir_ / "serve3.log");
  ExpectServes(client.get(), 5, good_ref);
  EXPECT_EQ(server->Terminate(), 0);
  const std::string log3 = ReadLog(dir_ / "serve3.log");
  EXPECT_NE(log3.find("v00000000000000000012.ctab: signature: 9 lines"), std::string::npos)
      << log3;
}

TEST_F(TrustServiceTest, WithoutTrustWarnsAndTakesUnsigned) {
  const std::string good = MakeTable({.variant = 1});
  const Reference ref(good);
  auto pub = TablePublisher::Create(dds_);
  ASSERT_TRUE(pub.ok());
  ASSERT_TRUE((*pub)->Publish("test_cell", 5, good.data(), good.size()).ok());
  ChildProcess server(Serve(false), (dir_ / "serve.log").string());
  auto client = Connect();
  ASSERT_TRUE(client);
  ASSERT_TRUE(WaitFor([&] {
    auto r = client->Query(kCollide, 2, nullptr, 200ms);
    return r.ok() && r->table_version == 5;
  }));
  ExpectServes(client.get(), 5, ref);
  EXPECT_EQ(server.Terminate(), 0);
  EXPECT_NE(ReadLog(dir_ / "serve.log").find("WARNING: no --trust"), std::string::npos);
  // A trust path that holds no key: the server refuses to start.
  fs::create_directories(dir_ / "empty");
  std::vector<std::string> args = Serve(false);
  args.push_back("--trust");
  args.push_back((dir_ / "empty").string());
  ChildProcess refused(args, (dir_ / "refused.log").string());
  EXPECT_EQ(refused.Wait(), 1);
  EXPECT_NE(ReadLog(dir_ / "refused.log").find("no .pub key"), std::string::npos);
}

}  // namespace
}  // namespace ctab::dds
