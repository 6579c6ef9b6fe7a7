// The signature file's strict format: a round trip, and truncated,
// oversized or otherwise malformed files refused with a reason.
#include "common/trust/signature_file.h"

#include <gtest/gtest.h>

#include "common/trust/sign_verify.h"

namespace ctab::trust {
namespace {

std::string Signed() {
  auto k = GenerateKey("k");
  EXPECT_TRUE(k.ok());
  const std::string bytes = "some table bytes";
  auto s = SignTable(*k, bytes.data(), bytes.size(), "line1", 1700000000000, 0xabcdefull, false);
  EXPECT_TRUE(s.ok());
  return FormatSignature(*s);
}

TEST(SignatureFileTest, RoundTrip) {
  const std::string text = Signed();
  EXPECT_LT(text.size(), 500u);
  auto s = ParseSignature(text, "sig");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->statement.cell, "line1");
  EXPECT_EQ(s->statement.version, 1700000000000u);
  EXPECT_EQ(s->statement.config_hash, 0xabcdefu);
  EXPECT_EQ(FormatSignature(*s), text);
}

TEST(SignatureFileTest, TruncatedAtEveryLengthRefused) {
  const std::string text = Signed();
  for (size_t n = 0; n < text.size(); ++n) {
    EXPECT_FALSE(ParseSignature(text.substr(0, n), "sig").ok()) << n;
  }
}

TEST(SignatureFileTest, OversizedRefused) {
  const std::string text = Signed();
  std::string big = text;
  big.insert(big.find("\ncell "), std::string(kMaxSignatureFileBytes, ' '));
  auto r = ParseSignature(big, "sig");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("more than"), std::string::npos) << r.status().message();
  EXPECT_FALSE(ParseSignature(text + text, "sig").ok());
}

TEST(SignatureFileTest, MalformedFieldsRefused) {
  const std::string text = Signed();
  auto with = [&](const std::string& field, const std::string& value) {
    const size_t p = text.find("\n" + field + " ") + field.size() + 2;
    return text.substr(0, p) + value + text.substr(text.find('\n', p));
  };
  const std::string bad[] = {
      with("version", "01700000000000"),        // leading zero: a second spelling
      with("version", "-1"),
      with("version", "18446744073709551616"),  // 2^64
      with("version", ""),
      with("cell", "line 1"),
      with("cell", std::string(64, 'a')),
      with("cell", ""),
      with("config-hash", "ABCDEF0000000000"),
      with("config-hash", "abcdef"),
      with("digest", "sha256:" + std::string(64, '0')),
      with("model-change", "maybe"),
      with("signature", std::string(126, '0')),
      with("key-id", "0123"),
      text.substr(0, text.find("\nmodel-change")) + text.substr(text.find("\nsignature")),
      std::string(text).replace(0, 4, "xtab"),
      std::string(text).insert(text.find("\nversion"), std::string(1, '\0')),
  };
  for (const std::string& b : bad) EXPECT_FALSE(ParseSignature(b, "sig").ok()) << b;
  EXPECT_TRUE(ParseSignature(with("version", "0"), "sig").ok());
}

}  // namespace
}  // namespace ctab::trust
