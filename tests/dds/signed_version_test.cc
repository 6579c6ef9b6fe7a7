// CheckVersion with trusted keys, and the signed tables a server loads from
// disk (cache entries with their stored signature, a --table file with
// TABLE.sig): every unsigned, forged, unknown-key, replayed, moved or
// remodelled version refused with its reason; a signed model change and a
// signed jump accepted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/trust/sign_verify.h"
#include "runtime/dds/signed_tables.h"
#include "runtime/dds/table_cache.h"
#include "runtime/dds/version_check.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using testing::MakeTable;

std::unique_ptr<LoadedTable> Open(const std::string& bytes, uint64_t version) {
  ctab_table* t = nullptr;
  EXPECT_EQ(ctab_open_memory(bytes.data(), bytes.size(), &t), 0);
  return MakeLoadedTable(t, version, bytes.size());
}

class SignedVersionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto k = trust::GenerateKey("publisher");
    auto r = trust::GenerateKey("rogue");
    ASSERT_TRUE(k.ok() && r.ok());
    key_ = *k;
    rogue_ = *r;
    trusted_ = trust::TrustedKeys::Of({key_.pub});
    live_bytes_ = MakeTable({.cell = "c1", .variant = 0, .config_hash = 7});
    next_ = MakeTable({.cell = "c1", .variant = 1, .config_hash = 7});
    live_ = Open(live_bytes_, 10);
    model_ = ModelOf(*live_, "the live table");
  }
  std::string Sign(const std::string& bytes, const std::string& cell, uint64_t version,
                   bool model_change = false, const trust::SecretKey* key = nullptr) {
    auto t = Open(bytes, 0);
    auto s = trust::SignTable(key ? *key : key_, bytes.data(), bytes.size(), cell, version,
                              t->config_hash, model_change);
    EXPECT_TRUE(s.ok());
    return trust::FormatSignature(*s);
  }
  VersionDecision Check(const std::string& bytes, uint64_t version, const std::string& sig,
                        uint64_t now_ms = 0, const VersionLimits& limits = {}) {
    VersionCandidate c{"c1", version, Open(bytes, 0)->content_hash, bytes.data(), bytes.size(),
                       sig};
    return CheckVersion(c, "c1", live_.get(), &model_, limits, now_ms, &trusted_);
  }
  trust::SecretKey key_, rogue_;
  trust::TrustedKeys trusted_;
  std::string live_bytes_, next_;
  std::unique_ptr<LoadedTable> live_;
  CellModel model_;
};

TEST_F(SignedVersionTest, SignedAcceptedEverythingElseRefused) {
  VersionDecision d = Check(next_, 11, Sign(next_, "c1", 11));
  ASSERT_EQ(d.verdict, Verdict::kAccept) << d.reason;
  EXPECT_EQ(d.signer, trust::KeyIdHex(key_.pub.id));
  EXPECT_FALSE(d.model_change);

  std::string forged = Sign(next_, "c1", 11);
  const size_t p = forged.find("\nsignature ") + 11;
  forged[p] = forged[p] == 'a' ? 'b' : 'a';
  std::string tampered = next_;
  tampered[tampered.size() / 2] ^= 0x20;
  const std::string old_for_5 = Sign(next_, "c1", 5);
  struct Bad {
    const char* name;
    const std::string* bytes;
    uint64_t version;
    std::string sig;
    const char* reason;
  } bads[] = {
      {"unsigned", &next_, 11, "", "unsigned (this server accepts signed versions only)"},
      {"forged", &next_, 11, forged, "does not verify"},
      {"unknown_key", &next_, 11, Sign(next_, "c1", 11, false, &rogue_), "unknown key"},
      {"replayed_5_as_11", &next_, 11, old_for_5, "signed for version 5, not 11"},
      {"moved_from_c2", &next_, 11, Sign(next_, "c2", 11), "signed for cell 'c2', not 'c1'"},
      // The digest is checked before the table is parsed: a tampered body
      // is refused by the signature, not by a section checksum.
      {"tampered_bytes", &tampered, 11, Sign(next_, "c1", 11), "signed digest"},
      {"garbage_signature", &next_, 11, "ctab-table-signature v1\nkey-id zz\n", "signature"},
  };
  for (const Bad& b : bads) {
    SCOPED_TRACE(b.name);
    VersionCandidate c{"c1", b.version, live_->content_hash, b.bytes->data(), b.bytes->size(),
                       b.sig};
    d = CheckVersion(c, "c1", live_.get(), &model_, {}, 0, &trusted_);
    EXPECT_EQ(d.verdict, Verdict::kReject);
    EXPECT_NE(d.reason.find(b.reason), std::string::npos) << d.reason;
    EXPECT_EQ(d.table, nullptr);
  }
}

TEST_F(SignedVersionTest, ModelChangeOnlyWhenSignedAsOne) {
  const std::string other_model = MakeTable({.cell = "c1", .variant = 1, .config_hash = 8});
  const std::string moved_robot = MakeTable({.cell = "c1", .variant = 1, .config_hash = 7,
                                             .grow_x = 0.25});
  VersionDecision d = Check(other_model, 11, Sign(other_model, "c1", 11));
  EXPECT_EQ(d.verdict, Verdict::kReject);
  EXPECT_NE(d.reason.find("config hash"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("not signed as a model change"), std::string::npos) << d.reason;
  d = Check(moved_robot, 11, Sign(moved_robot, "c1", 11));
  EXPECT_EQ(d.verdict, Verdict::kReject);
  EXPECT_NE(d.reason.find("workspace"), std::string::npos) << d.reason;

  d = Check(other_model, 11, Sign(other_model, "c1", 11, true));
  ASSERT_EQ(d.verdict, Verdict::kAccept) << d.reason;
  EXPECT_TRUE(d.model_change);
  // Same model, flag set: accepted, and no change of model to apply.
  d = Check(next_, 11, Sign(next_, "c1", 11, true));
  ASSERT_EQ(d.verdict, Verdict::kAccept) << d.reason;
  EXPECT_FALSE(d.model_change);
  // The robot count a query carries is never waived.
  const std::string nine = MakeTable({.cell = "c1",
                                      .robots = {"a", "b", "c", "d", "e", "f", "g", "h", "i"},
                                      .variant = 1, .config_hash = 8});
  d = Check(nine, 11, Sign(nine, "c1", 11, true));
  EXPECT_EQ(d.verdict, Verdict::kReject);
  EXPECT_NE(d.reason.find("9 robots"), std::string::npos) << d.reason;
}

TEST_F(SignedVersionTest, JumpAllowedOnlyWhenSigned) {
  const uint64_t now_ms = 1700000000000;
  const VersionLimits limits{.max_version_jump = 1000};
  const uint64_t far = now_ms + 10 * 1000;
  // Unsigned, no trusted keys: refused as a jump.
  VersionCandidate c{"c1", far, Open(next_, 0)->content_hash, next_.data(), next_.size(), ""};
  VersionDecision d = CheckVersion(c, "c1", live_.get(), &model_, limits, now_ms, nullptr);
  EXPECT_EQ(d.verdict, Verdict::kReject);
  EXPECT_NE(d.reason.find("ahead"), std::string::npos) << d.reason;
  // Signed: accepted.
  d = Check(next_, far, Sign(next_, "c1", far), now_ms, limits);
  EXPECT_EQ(d.verdict, Verdict::kAccept) << d.reason;
  // Not even signed: the largest number, after which nothing could follow.
  d = Check(next_, UINT64_MAX, Sign(next_, "c1", UINT64_MAX), now_ms, limits);
  EXPECT_EQ(d.verdict, Verdict::kReject);
  EXPECT_NE(d.reason.find("largest version number"), std::string::npos) << d.reason;
}

class SignedTablesOnDiskTest : public SignedVersionTest {
 protected:
  void SetUp() override {
    SignedVersionTest::SetUp();
    dir_ = fs::temp_directory_path() /
           ("ctab_signed_tables_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(SignedTablesOnDiskTest, CacheEntriesNeedTheirSignature) {
  TableCache cache((dir_ / "cache").string(), "c1", 10);
  ASSERT_TRUE(cache.Init().ok());
  const std::string v3 = MakeTable({.cell = "c1", .variant = 3, .config_hash = 7});
  ASSERT_TRUE(StoreEntrySignature(cache, 20, Sign(next_, "c1", 20)).ok());
  ASSERT_TRUE(cache.Store(20, next_.data(), next_.size()).ok());
  std::string signer;
  auto load = [&](std::vector<std::string>* notes) -> std::unique_ptr<LoadedTable> {
    auto r = LoadNewestSignedEntry(trusted_, cache, "c1", 1 << 20, &model_, notes, &signer);
    return r.ok() ? std::move(*r) : nullptr;
  };
  std::vector<std::string> notes;
  auto t = load(&notes);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->version, 20u);
  EXPECT_TRUE(notes.empty());
  EXPECT_EQ(signer, trust::KeyIdHex(key_.pub.id));

  // Newer entries that must be skipped, newest first: no signature; a
  // signature of another version (an entry renamed to a newer number); a
  // body replaced under its signature. Entry 20 still serves.
  ASSERT_TRUE(cache.Store(21, v3.data(), v3.size()).ok());
  ASSERT_TRUE(StoreEntrySignature(cache, 22, Sign(v3, "c1", 5)).ok());
  ASSERT_TRUE(cache.Store(22, v3.data(), v3.size()).ok());
  ASSERT_TRUE(StoreEntrySignature(cache, 23, Sign(next_, "c1", 23)).ok());
  ASSERT_TRUE(cache.Store(23, v3.data(), v3.size()).ok());
  notes.clear();
  t = load(&notes);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->version, 20u);
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_NE(notes[0].find("signed digest"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("signed for version 5, not 22"), std::string::npos) << notes[1];
  EXPECT_NE(notes[2].find("no usable signature"), std::string::npos) << notes[2];

  // Another model: skipped unless signed as a model change.
  const std::string other = MakeTable({.cell = "c1", .variant = 4, .config_hash = 8});
  ASSERT_TRUE(StoreEntrySignature(cache, 24, Sign(other, "c1", 24)).ok());
  ASSERT_TRUE(cache.Store(24, other.data(), other.size()).ok());
  notes.clear();
  t = load(&notes);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->version, 20u);
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("not signed as a model change"), std::string::npos) << notes[0];
  ASSERT_TRUE(StoreEntrySignature(cache, 24, Sign(other, "c1", 24, true)).ok());
  t = load(nullptr);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->version, 24u);
  EXPECT_EQ(t->config_hash, 8u);
}

TEST_F(SignedTablesOnDiskTest, SignaturesOfPrunedEntriesRemoved) {
  TableCache cache((dir_ / "cache").string(), "c1", 1);
  ASSERT_TRUE(cache.Init().ok());
  // Temporary files a crash left beside entry 30's signature (the atomic
  // writer's names, and an earlier server's).
  const std::string tmp30 = EntrySignaturePath(cache, 30) + ".tmp.999999.3";
  const std::string old_tmp30 = EntrySignaturePath(cache, 30) + ".tmp";
  for (uint64_t v : {30, 31, 32}) {
    ASSERT_TRUE(StoreEntrySignature(cache, v, Sign(next_, "c1", v)).ok());
    if (v == 30) {
      std::ofstream(tmp30) << "partial";
      std::ofstream(old_tmp30) << "partial";
    }
    ASSERT_TRUE(cache.Store(v, next_.data(), next_.size()).ok());
  }
  // keep = 1: entry 32 and its signature; 31's signature lingers until the
  // next store, 30's is gone, and so are its temporary files.
  EXPECT_FALSE(fs::exists(EntrySignaturePath(cache, 30)));
  EXPECT_FALSE(fs::exists(tmp30));
  EXPECT_FALSE(fs::exists(old_tmp30));
  for (const auto& e : fs::directory_iterator(dir_ / "cache")) {
    EXPECT_EQ(e.path().string().find(".sig.tmp"), std::string::npos) << e.path();
  }
  EXPECT_TRUE(fs::exists(EntrySignaturePath(cache, 32)));
  EXPECT_TRUE(fs::exists(cache.EntryPath(32)));
  EXPECT_FALSE(fs::exists(cache.EntryPath(31)));
}

TEST_F(SignedTablesOnDiskTest, TableFileNeedsItsSignature) {
  const std::string path = (dir_ / "t.ctab").string();
  std::ofstream(path, std::ios::binary) << next_;
  std::string signer;
  auto r = OpenSignedTable(trusted_, path, "c1", 1 << 20, &signer);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("needs its signature"), std::string::npos);
  std::ofstream(path + ".sig", std::ios::binary) << Sign(next_, "c1", 44);
  r = OpenSignedTable(trusted_, path, "c1", 1 << 20, &signer);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ((*r)->version, 44u);  // serves as the signed version
  EXPECT_EQ(signer, trust::KeyIdHex(key_.pub.id));
  // For another cell, or by an unknown key: refused.
  EXPECT_FALSE(OpenSignedTable(trusted_, path, "c2", 1 << 20, &signer).ok());
  std::ofstream(path + ".sig", std::ios::binary | std::ios::trunc)
      << Sign(next_, "c1", 44, false, &rogue_);
  r = OpenSignedTable(trusted_, path, "c1", 1 << 20, &signer);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("unknown key"), std::string::npos);
}

}  // namespace
}  // namespace ctab::dds
