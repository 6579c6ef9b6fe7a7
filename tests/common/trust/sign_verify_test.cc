// Signing and verifying: the round trip, and every tamper refused (a byte of
// the table, the cell, the version, the config hash, the key id, the
// signature bytes, the flag), unknown keys, and rotation (two keys trusted).
#include "common/trust/sign_verify.h"

#include <gtest/gtest.h>

#include <string>

namespace ctab::trust {
namespace {

constexpr uint64_t kConfigHash = 0x1234abcd5678ef90ull;

class SignVerifyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto k = GenerateKey("test");
    ASSERT_TRUE(k.ok());
    key_ = *k;
    trusted_ = TrustedKeys::Of({key_.pub});
    table_.resize(5000);
    for (size_t i = 0; i < table_.size(); ++i) table_[i] = static_cast<char>(i * 131 + 7);
  }
  std::string Sign(const std::string& bytes, const std::string& cell, uint64_t version,
                   bool model_change = false, const SecretKey* key = nullptr) {
    auto s = SignTable(key ? *key : key_, bytes.data(), bytes.size(), cell, version, kConfigHash,
                       model_change);
    EXPECT_TRUE(s.ok());
    return FormatSignature(*s);
  }
  SignatureCheck Verify(const std::string& sig, const std::string& bytes, const std::string& cell,
                        uint64_t version, uint64_t config_hash = kConfigHash) {
    return VerifyTableSignature(trusted_, sig, bytes.data(), bytes.size(),
                                {cell, version, config_hash});
  }
  // The text of sig with the value of field replaced.
  static std::string WithField(const std::string& sig, const std::string& field,
                               const std::string& value) {
    const size_t p = sig.find("\n" + field + " ") + field.size() + 2;
    const size_t e = sig.find('\n', p);
    return sig.substr(0, p) + value + sig.substr(e);
  }
  SecretKey key_;
  TrustedKeys trusted_;
  std::string table_;
};

TEST_F(SignVerifyTest, RoundTrip) {
  const std::string sig = Sign(table_, "line1", 5);
  const SignatureCheck c = Verify(sig, table_, "line1", 5);
  EXPECT_TRUE(c.valid()) << c.reason;
  EXPECT_EQ(c.state, SignatureState::kValid);
  ASSERT_NE(c.signer, nullptr);
  EXPECT_EQ(c.signer->id, key_.pub.id);
  EXPECT_EQ(c.signature.statement.version, 5u);
  EXPECT_FALSE(c.signature.statement.model_change);
  // A file at rest: the version as signed.
  const SignatureCheck at_rest =
      VerifyTableSignature(trusted_, sig, table_.data(), table_.size(), {"line1", {}, {}});
  EXPECT_TRUE(at_rest.valid()) << at_rest.reason;
  EXPECT_STREQ(SignatureStateName(c.state), "valid");
}

TEST_F(SignVerifyTest, UnsignedIsNone) {
  const SignatureCheck c = Verify("", table_, "line1", 5);
  EXPECT_EQ(c.state, SignatureState::kNone);
  EXPECT_FALSE(c.valid());
  EXPECT_STREQ(SignatureStateName(c.state), "none");
}

TEST_F(SignVerifyTest, EveryByteOfTheTableCounts) {
  const std::string sig = Sign(table_, "line1", 5);
  // First, middle, last byte: the digest covers the whole file.
  for (size_t pos : {size_t{0}, table_.size() / 2, table_.size() - 1}) {
    std::string t = table_;
    t[pos] ^= 1;
    const SignatureCheck c = Verify(sig, t, "line1", 5);
    EXPECT_EQ(c.state, SignatureState::kInvalid) << pos;
    EXPECT_NE(c.reason.find("digest"), std::string::npos) << c.reason;
  }
  EXPECT_EQ(Verify(sig, table_ + "x", "line1", 5).state, SignatureState::kInvalid);
  EXPECT_EQ(Verify(sig, table_.substr(1), "line1", 5).state, SignatureState::kInvalid);
}

TEST_F(SignVerifyTest, ReplayedMovedOrRemodelledRefused) {
  const std::string sig = Sign(table_, "line1", 5);
  // Replayed under a new number.
  SignatureCheck c = Verify(sig, table_, "line1", 9);
  EXPECT_EQ(c.state, SignatureState::kInvalid);
  EXPECT_NE(c.reason.find("signed for version 5, not 9"), std::string::npos) << c.reason;
  // Moved to another cell.
  c = Verify(sig, table_, "line2", 5);
  EXPECT_EQ(c.state, SignatureState::kInvalid);
  EXPECT_NE(c.reason.find("signed for cell 'line1', not 'line2'"), std::string::npos) << c.reason;
  // Presented as another model's table.
  c = Verify(sig, table_, "line1", 5, kConfigHash ^ 1);
  EXPECT_EQ(c.state, SignatureState::kInvalid);
  EXPECT_NE(c.reason.find("config hash"), std::string::npos) << c.reason;
}

TEST_F(SignVerifyTest, EditedClaimsDoNotVerify) {
  const std::string sig = Sign(table_, "line1", 5);
  // The claims rewritten to match what the attacker presents: the claims
  // check passes, the signature over the rebuilt statement does not.
  struct Edit {
    const char* field;
    std::string value;
    std::string cell;
    uint64_t version;
    uint64_t config_hash;
  } edits[] = {
      {"version", "9", "line1", 9, kConfigHash},
      {"cell", "line2", "line2", 5, kConfigHash},
      {"config-hash", "1234abcd5678ef91", "line1", 5, kConfigHash ^ 1},
      {"model-change", "yes", "line1", 5, kConfigHash},
  };
  for (const Edit& e : edits) {
    SCOPED_TRACE(e.field);
    const std::string forged = WithField(sig, e.field, e.value);
    ASSERT_NE(forged, sig);
    const SignatureCheck c = Verify(forged, table_, e.cell, e.version, e.config_hash);
    EXPECT_EQ(c.state, SignatureState::kInvalid);
    EXPECT_NE(c.reason.find("does not verify"), std::string::npos) << c.reason;
  }
  // The digest claim rewritten to another table's: refused as not this
  // table's digest.
  std::string other = table_;
  other[10] ^= 4;
  const std::string other_sig = Sign(other, "line1", 5);
  const size_t p = other_sig.find("digest ");
  const std::string digest_line = other_sig.substr(p, other_sig.find('\n', p) - p);
  std::string forged = sig;
  const size_t q = forged.find("digest ");
  forged.replace(q, forged.find('\n', q) - q, digest_line);
  const SignatureCheck c = Verify(forged, other, "line1", 5);
  EXPECT_EQ(c.state, SignatureState::kInvalid);
  EXPECT_NE(c.reason.find("does not verify"), std::string::npos) << c.reason;
}

TEST_F(SignVerifyTest, SignatureBytesAndKeyIdTampered) {
  const std::string sig = Sign(table_, "line1", 5);
  // Every fourth hex digit of the signature flipped, one at a time.
  const size_t p = sig.find("\nsignature ") + 11;
  int refused = 0, tried = 0;
  for (size_t i = p; i < p + 128; i += 4) {
    std::string t = sig;
    t[i] = t[i] == '0' ? '1' : '0';
    ++tried;
    if (Verify(t, table_, "line1", 5).state == SignatureState::kInvalid) ++refused;
  }
  EXPECT_EQ(refused, tried);
  // Another key id: unknown.
  auto other = GenerateKey("other");
  ASSERT_TRUE(other.ok());
  const SignatureCheck c =
      Verify(WithField(sig, "key-id", KeyIdHex(other->pub.id)), table_, "line1", 5);
  EXPECT_EQ(c.state, SignatureState::kInvalid);
  EXPECT_NE(c.reason.find("unknown key " + KeyIdHex(other->pub.id)), std::string::npos)
      << c.reason;
}

TEST_F(SignVerifyTest, UnknownKeyAndRotation) {
  auto next = GenerateKey("next");
  ASSERT_TRUE(next.ok());
  const std::string by_next = Sign(table_, "line1", 6, false, &*next);
  const std::string by_old = Sign(table_, "line1", 5);
  // Only the old key trusted: the new one is unknown.
  SignatureCheck c = Verify(by_next, table_, "line1", 6);
  EXPECT_EQ(c.state, SignatureState::kInvalid);
  EXPECT_NE(c.reason.find("unknown key"), std::string::npos) << c.reason;
  // Rotation: both trusted, both verify, each names its signer.
  trusted_ = TrustedKeys::Of({key_.pub, next->pub});
  c = Verify(by_next, table_, "line1", 6);
  ASSERT_TRUE(c.valid()) << c.reason;
  EXPECT_EQ(c.signer->id, next->pub.id);
  c = Verify(by_old, table_, "line1", 5);
  ASSERT_TRUE(c.valid()) << c.reason;
  EXPECT_EQ(c.signer->id, key_.pub.id);
  // The old key retired: its signatures no longer verify.
  trusted_ = TrustedKeys::Of({next->pub});
  EXPECT_EQ(Verify(by_old, table_, "line1", 5).state, SignatureState::kInvalid);
  // A key id that names a trusted key, with another key's signature bytes.
  std::string mixed = by_next;
  const size_t a = mixed.find("\nsignature ") + 11, b = by_old.find("\nsignature ") + 11;
  mixed.replace(a, 128, by_old.substr(b, 128));
  EXPECT_EQ(Verify(mixed, table_, "line1", 6).state, SignatureState::kInvalid);
}

TEST_F(SignVerifyTest, ModelChangeFlagIsSigned) {
  const std::string sig = Sign(table_, "line1", 5, true);
  const SignatureCheck c = Verify(sig, table_, "line1", 5);
  ASSERT_TRUE(c.valid()) << c.reason;
  EXPECT_TRUE(c.signature.statement.model_change);
  // Cleared by an attacker: no longer verifies (the flag is in the statement).
  EXPECT_EQ(Verify(WithField(sig, "model-change", "no"), table_, "line1", 5).state,
            SignatureState::kInvalid);
}

TEST_F(SignVerifyTest, StatementSeparatesFields) {
  // Cell "ab" version x and cell "a" ... cannot give the same bytes: the
  // length prefix and fixed-width integers keep fields apart.
  Statement a, b;
  a.cell = "ab";
  b.cell = "a";
  a.version = b.version = 7;
  EXPECT_NE(StatementBytes(a), StatementBytes(b));
  Statement c = a;
  c.model_change = true;
  EXPECT_NE(StatementBytes(a), StatementBytes(c));
  EXPECT_EQ(StatementBytes(a).rfind("ctab signed table version v1", 0), 0u);
}

}  // namespace
}  // namespace ctab::trust
