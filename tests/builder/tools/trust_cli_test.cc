// `ctab-build keygen`, `ctab-build sign` and `ctab info --trust` as
// processes: key file modes and no overwrite without --force, a signature
// for a table at rest, and info's signer and `signature: valid | invalid |
// none` with its exit status.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/builder/tools/cli_run.h"

namespace ctab {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::RunCtabBuild;
using testing::ShellQuote;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

mode_t Mode(const fs::path& p) {
  struct stat st;
  EXPECT_EQ(::stat(p.c_str(), &st), 0);
  return st.st_mode & 07777;
}

// `ctab ARGS` with stdout and stderr through files in dir.
CliRun RunCtab(const std::string& args, const fs::path& dir) {
  const std::string cmd = std::string(CTAB_BINARY_DIR) + "/runtime/tools/ctab " + args + " > " +
                          ShellQuote((dir / "out").string()) + " 2> " +
                          ShellQuote((dir / "err").string());
  CliRun r;
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = Read(dir / "out");
  r.err = Read(dir / "err");
  return r;
}

class TrustCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ctab_trust_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "trusted");
    table_ = dir_ / "t.ctab";
    fs::copy_file(fs::path(CTAB_SOURCE_DIR) / "tests/runtime/golden/v3_two_delta_4d.ctab", table_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Q(const fs::path& p) const { return ShellQuote(p.string()); }
  fs::path dir_, table_;
};

TEST_F(TrustCliTest, KeygenSignInfo) {
  const fs::path key = dir_ / "k";
  CliRun r = RunCtabBuild("keygen --out " + Q(key) + " --comment 'line 1 key'", dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Mode(key), 0600u);
  EXPECT_EQ(Mode(dir_ / "k.pub"), 0644u);
  const std::string pub = Read(dir_ / "k.pub");
  const size_t id_at = pub.find("key-id ") + 7;
  const std::string key_id = pub.substr(id_at, 16);
  EXPECT_NE(r.out.find("key id " + key_id), std::string::npos) << r.out;
  EXPECT_NE(pub.find("comment line 1 key\n"), std::string::npos);

  // No overwrite without --force.
  const std::string secret = Read(key);
  r = RunCtabBuild("keygen --out " + Q(key), dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("exists"), std::string::npos) << r.err;
  EXPECT_EQ(Read(key), secret);

  // Sign at rest; a table of another cell is refused.
  r = RunCtabBuild("sign " + Q(table_) + " --key " + Q(key) + " --cell two_delta --version 5",
                   dir_);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string sig = Read(dir_ / "t.ctab.sig");
  EXPECT_NE(sig.find("\nversion 5\n"), std::string::npos) << sig;
  EXPECT_NE(sig.find("key-id " + key_id), std::string::npos);
  r = RunCtabBuild("sign " + Q(table_) + " --key " + Q(key) + " --cell other --version 5 --out " +
                       Q(dir_ / "o.sig"),
                   dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("for cell 'two_delta', not 'other'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o.sig"));
  // A private key others may read is refused.
  fs::permissions(key, fs::perms::others_read, fs::perm_options::add);
  r = RunCtabBuild("sign " + Q(table_) + " --key " + Q(key) + " --cell two_delta --version 6 --out " +
                       Q(dir_ / "o.sig"),
                   dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("mode 0604"), std::string::npos) << r.err;
  fs::permissions(key, fs::perms::others_read, fs::perm_options::remove);

  // ctab info --trust: valid with the key trusted (file or directory).
  fs::copy_file(dir_ / "k.pub", dir_ / "trusted" / "k.pub");
  for (const fs::path& trust : {dir_ / "k.pub", dir_ / "trusted"}) {
    r = RunCtab("info " + Q(table_) + " --trust " + Q(trust), dir_);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("signer:          " + key_id + " (line 1 key, trusted)"),
              std::string::npos) << r.out;
    EXPECT_NE(r.out.find("signature:       valid"), std::string::npos) << r.out;
  }
  // Another key only: invalid, unknown key.
  ASSERT_EQ(RunCtabBuild("keygen --out " + Q(dir_ / "other"), dir_).status, 0);
  r = RunCtab("info " + Q(table_) + " --trust " + Q(dir_ / "other.pub"), dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("signature:       invalid (signed by unknown key " + key_id),
            std::string::npos) << r.out;
  // The signed version edited in the file: invalid.
  std::string edited = sig;
  edited.replace(edited.find("\nversion 5\n"), 11, "\nversion 9\n");
  std::ofstream(dir_ / "edited.sig", std::ios::binary) << edited;
  r = RunCtab("info " + Q(table_) + " --trust " + Q(dir_ / "k.pub") + " --signature " +
                  Q(dir_ / "edited.sig"),
              dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("signature:       invalid (signature does not verify"), std::string::npos)
      << r.out;
  // No signature file: none.
  fs::remove(dir_ / "t.ctab.sig");
  r = RunCtab("info " + Q(table_) + " --trust " + Q(dir_ / "k.pub"), dir_);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("signature:       none"), std::string::npos) << r.out;
  // Without --trust, info says nothing about signatures and succeeds.
  r = RunCtab("info " + Q(table_), dir_);
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out.find("signature"), std::string::npos);
}

}  // namespace
}  // namespace ctab
