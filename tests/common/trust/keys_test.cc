// Key pairs and their files: modes, refusal to overwrite, strict parsing,
// key ids, trust sets from a file or a directory.
#include "common/trust/keys.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/trust/field_lines.h"
#include "common/trust/trusted_keys.h"

namespace ctab::trust {
namespace {

namespace fs = std::filesystem;

class KeysTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ctab_trust_keys_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  static void Write(const std::string& p, const std::string& text) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
  }
  static mode_t Mode(const std::string& p) {
    struct stat st;
    EXPECT_EQ(::stat(p.c_str(), &st), 0);
    return st.st_mode & 07777;
  }
  fs::path dir_;
};

TEST_F(KeysTest, WritesPairWithModesAndRefusesToOverwrite) {
  const mode_t old_umask = ::umask(0);  // a permissive umask must not widen the key's mode
  auto key = GenerateKey("line 1 publisher");
  ASSERT_TRUE(key.ok());
  const std::string name = Path("k");
  ASSERT_TRUE(WriteKeyPair(*key, name, false).ok());
  ::umask(old_umask);
  EXPECT_EQ(Mode(name), 0600u);
  EXPECT_EQ(Mode(name + ".pub"), 0644u);

  // Both files name the key id; the public one holds no secret.
  const std::string pub_text = Read(name + ".pub");
  EXPECT_NE(pub_text.find("key-id " + KeyIdHex(key->pub.id)), std::string::npos);
  EXPECT_NE(pub_text.find("comment line 1 publisher\n"), std::string::npos);
  EXPECT_EQ(pub_text.find("seed"), std::string::npos);

  // No overwrite without force (either file); force replaces both.
  const std::string before = Read(name);
  auto other = GenerateKey("other");
  ASSERT_TRUE(other.ok());
  EXPECT_FALSE(WriteKeyPair(*other, name, false).ok());
  EXPECT_EQ(Read(name), before);
  fs::remove(name);
  EXPECT_FALSE(WriteKeyPair(*other, name, false).ok());  // the .pub is still there
  ASSERT_TRUE(WriteKeyPair(*other, name, true).ok());
  EXPECT_NE(Read(name), before);
  EXPECT_EQ(Mode(name), 0600u);

  // The files read back to the same key.
  auto sk = ReadSecretKey(name);
  ASSERT_TRUE(sk.ok()) << sk.status().ToString();
  EXPECT_EQ(sk->pub.id, other->pub.id);
  EXPECT_EQ(sk->sk, other->sk);
  auto pk = ReadPublicKey(name + ".pub");
  ASSERT_TRUE(pk.ok()) << pk.status().ToString();
  EXPECT_EQ(pk->key, other->pub.key);
  EXPECT_EQ(pk->comment, "other");
}

TEST_F(KeysTest, PrivateKeyReadableByOthersIsRefused) {
  auto key = GenerateKey("k");
  ASSERT_TRUE(key.ok());
  const std::string name = Path("k");
  ASSERT_TRUE(WriteKeyPair(*key, name, false).ok());
  ASSERT_EQ(::chmod(name.c_str(), 0640), 0);
  auto r = ReadSecretKey(name);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("mode 0640"), std::string::npos) << r.status().message();
  ASSERT_EQ(::chmod(name.c_str(), 0600), 0);
  EXPECT_TRUE(ReadSecretKey(name).ok());
}

TEST_F(KeysTest, KeyIdsAreDistinctAndChecked) {
  auto a = GenerateKey("a"), b = GenerateKey("b");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->pub.id, b->pub.id);
  EXPECT_EQ(KeyIdOf(a->pub.key), a->pub.id);
  EXPECT_EQ(KeyIdHex(a->pub.id).size(), 16u);

  // A public key file whose key id is another key's: refused.
  std::string text = FormatPublicKey(a->pub);
  const std::string ida = KeyIdHex(a->pub.id), idb = KeyIdHex(b->pub.id);
  std::string swapped = text;
  swapped.replace(swapped.find(ida), ida.size(), idb);
  auto r = ParsePublicKey(swapped, "swapped");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not the id of the key"), std::string::npos);
  EXPECT_TRUE(ParsePublicKey(text, "ok").ok());
}

TEST_F(KeysTest, StrictParsing) {
  auto a = GenerateKey("a");
  ASSERT_TRUE(a.ok());
  const std::string text = FormatPublicKey(a->pub);
  ASSERT_TRUE(ParsePublicKey(text, "t").ok());
  std::string upper = text;
  const size_t p = upper.find("public ") + 7;
  for (size_t i = p; i < p + 64; ++i) upper[i] = static_cast<char>(std::toupper(upper[i]));
  const std::string bad[] = {
      text.substr(0, text.size() - 1),        // no final newline
      text + "extra line\n",                  // a line too many
      "\n" + text,                            // an empty first line
      std::string(text).replace(0, 4, "CTAB"),  // header
      upper == text ? std::string("x") : upper, // upper-case hex
      std::string(text).insert(text.find('\n'), "\r"),  // CR
      text.substr(0, text.find("comment")),   // comment line missing
      FormatSecretKey(*a),                    // a private key where a public one belongs
  };
  for (const std::string& b : bad) {
    EXPECT_FALSE(ParsePublicKey(b, "bad").ok()) << b;
  }
  // Too large a file is refused before parsing.
  const std::string big = Path("big.pub");
  Write(big, text + std::string(2000, '#'));
  EXPECT_FALSE(ReadPublicKey(big).ok());
}

TEST_F(KeysTest, TrustSetFromFileOrDirectory) {
  auto a = GenerateKey("old"), b = GenerateKey("new");
  ASSERT_TRUE(a.ok() && b.ok());
  const fs::path keys = dir_ / "keys";
  fs::create_directories(keys);
  ASSERT_TRUE(WriteKeyPair(*a, (dir_ / "old").string(), false).ok());
  ASSERT_TRUE(WriteKeyPair(*b, (dir_ / "new").string(), false).ok());
  fs::copy_file(dir_ / "old.pub", keys / "old.pub");
  fs::copy_file(dir_ / "new.pub", keys / "new.pub");
  Write((keys / "README").string(), "not a key\n");  // ignored: not .pub

  auto one = TrustedKeys::Load((dir_ / "old.pub").string());
  ASSERT_TRUE(one.ok()) << one.status().ToString();
  EXPECT_EQ(one->keys().size(), 1u);
  EXPECT_NE(one->Find(a->pub.id), nullptr);
  EXPECT_EQ(one->Find(b->pub.id), nullptr);

  auto both = TrustedKeys::Load(keys.string());
  ASSERT_TRUE(both.ok()) << both.status().ToString();
  EXPECT_EQ(both->keys().size(), 2u);
  EXPECT_NE(both->Find(a->pub.id), nullptr);
  EXPECT_NE(both->Find(b->pub.id), nullptr);

  // A malformed .pub in the directory fails the whole load.
  Write((keys / "broken.pub").string(), "ctab-ed25519-public-key v1\n");
  EXPECT_FALSE(TrustedKeys::Load(keys.string()).ok());
  // So does an empty directory, and a private key given as a trust file.
  fs::create_directories(dir_ / "empty");
  EXPECT_FALSE(TrustedKeys::Load((dir_ / "empty").string()).ok());
  EXPECT_FALSE(TrustedKeys::Load((dir_ / "old").string()).ok());
}

}  // namespace
}  // namespace ctab::trust
