// WriteFileAtomically: creates and replaces whole files, names the failing
// step and path, and never leaves its temporary file behind.
#include "common/atomic_file.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ctab {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "ctab_atomic_file_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    ::chmod(dir_.c_str(), 0755);
    fs::remove_all(dir_);
  }
  static std::string Read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    return names;
  }
  std::string dir_;
};

TEST_F(AtomicFileTest, WritesANewFile) {
  const std::string path = dir_ + "/a.bin";
  std::string bytes(100000, '\0');
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 131 + 7);
  ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
  EXPECT_EQ(Read(path), bytes);
  EXPECT_EQ(Names(), std::vector<std::string>{"a.bin"});
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 0777, 0644 & ~mask);
}

TEST_F(AtomicFileTest, WritesAnEmptyFile) {
  const std::string path = dir_ + "/empty";
  ASSERT_TRUE(WriteFileAtomically(path, "").ok());
  EXPECT_TRUE(fs::exists(path));
  EXPECT_EQ(fs::file_size(path), 0u);
}

TEST_F(AtomicFileTest, ReplacesAnExistingFileAsAWhole) {
  const std::string path = dir_ + "/t.ctab";
  ASSERT_TRUE(WriteFileAtomically(path, std::string(5000, 'o')).ok());
  // A reader that opened the old file keeps the old contents: the new file
  // is a new inode renamed over the name, not the old one overwritten.
  std::ifstream old_reader(path, std::ios::binary);
  ASSERT_TRUE(old_reader.good());
  ASSERT_TRUE(WriteFileAtomically(path, "new").ok());
  EXPECT_EQ(Read(path), "new");
  std::stringstream old;
  old << old_reader.rdbuf();
  EXPECT_EQ(old.str(), std::string(5000, 'o'));
  EXPECT_EQ(Names(), std::vector<std::string>{"t.ctab"});
}

TEST_F(AtomicFileTest, NoSyncWritesTheSameBytes) {
  const std::string path = dir_ + "/w.out";
  ASSERT_TRUE(WriteFileAtomically(path, "first", FileSync::kNoSync).ok());
  ASSERT_TRUE(WriteFileAtomically(path, "second", FileSync::kNoSync).ok());
  EXPECT_EQ(Read(path), "second");
  EXPECT_EQ(Names(), std::vector<std::string>{"w.out"});
}

TEST_F(AtomicFileTest, MissingDirectoryIsAnIoErrorNamingIt) {
  const std::string path = dir_ + "/no/such/dir/x.ctab";
  const Status s = WriteFileAtomically(path, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find(path), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("cannot create a temporary file in " + dir_ + "/no/such/dir"),
            std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("No such file or directory"), std::string::npos) << s.message();
  EXPECT_TRUE(Names().empty());
}

TEST_F(AtomicFileTest, NoFileNameIsAnError) {
  const Status s = WriteFileAtomically(dir_ + "/", "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no file name"), std::string::npos) << s.message();
  EXPECT_TRUE(Names().empty());
}

// Root ignores directory permissions, so the write runs in a child process
// that, when root, first becomes nobody. The child reports through its exit
// code: 0 only when the write failed with the expected message and left the
// old file as it was.
TEST_F(AtomicFileTest, ReadOnlyDirectoryIsAnIoErrorAndKeepsTheOldFile) {
  const std::string path = dir_ + "/t.ctab";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  ASSERT_EQ(::chmod(path.c_str(), 0666), 0);
  ASSERT_EQ(::chmod(dir_.c_str(), 0555), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(10);
    const Status s = WriteFileAtomically(path, "new");
    if (s.ok()) ::_exit(11);
    if (s.code() != StatusCode::kIoError) ::_exit(12);
    if (s.message().find(path + ": cannot create a temporary file in " + dir_) ==
        std::string::npos) {
      ::_exit(13);
    }
    if (s.message().find("Permission denied") == std::string::npos) ::_exit(14);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "child step failed (10 setuid, 11 ok, 12 code, 13/14 text)";
  EXPECT_EQ(Read(path), "old");
  EXPECT_EQ(Names(), std::vector<std::string>{"t.ctab"});
}

// The rename step fails (the target is a non-empty directory) after the
// temporary file was written: the error names the step, and the temporary
// file is gone.
TEST_F(AtomicFileTest, FailedRenameLeavesNoTemporaryFile) {
  const std::string path = dir_ + "/occupied";
  fs::create_directory(path);
  std::ofstream(path + "/keep") << "x";
  const Status s = WriteFileAtomically(path, "bytes");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find(path + ": rename " + path + ".tmp."), std::string::npos)
      << s.message();
  EXPECT_EQ(Names(), std::vector<std::string>{"occupied"});
  EXPECT_TRUE(fs::is_directory(path));
}

TEST_F(AtomicFileTest, RelativePathUsesTheCurrentDirectory) {
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  const Status s = WriteFileAtomically("rel.txt", "r");
  fs::current_path(cwd);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(Read(dir_ + "/rel.txt"), "r");
  EXPECT_EQ(Names(), std::vector<std::string>{"rel.txt"});
}

TEST_F(AtomicFileTest, HooksNameTheTemporaryFileAndVerifyItBeforeTheRename) {
  const std::string path = dir_ + "/entry";
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  int names = 0;
  std::string verified_path, verified_bytes;
  AtomicWriteHooks hooks;
  hooks.temp_name = [&] { return dir_ + "/.tmp.mine." + std::to_string(names++); };
  hooks.verify = [&](const std::string& tmp) {
    verified_path = tmp;
    verified_bytes = Read(tmp);  // the whole file is there before the rename
    return Status::Ok();
  };
  // A leftover with the first name is skipped, not overwritten.
  { std::ofstream(dir_ + "/.tmp.mine.0") << "stale"; }
  ASSERT_TRUE(WriteFileAtomically(path, "new bytes", FileSync::kDurable, hooks).ok());
  EXPECT_EQ(verified_path, dir_ + "/.tmp.mine.1");
  EXPECT_EQ(verified_bytes, "new bytes");
  EXPECT_EQ(Read(path), "new bytes");
  EXPECT_EQ(Read(dir_ + "/.tmp.mine.0"), "stale");

  // A failed check is returned as is; the old file stays, the temporary goes.
  hooks.verify = [](const std::string&) { return Status::Corrupt("read back differs"); };
  const Status s = WriteFileAtomically(path, "bad", FileSync::kDurable, hooks);
  EXPECT_EQ(s.code(), StatusCode::kCorrupt) << s.ToString();
  EXPECT_NE(s.message().find("read back differs"), std::string::npos) << s.ToString();
  EXPECT_EQ(Read(path), "new bytes");
  std::vector<std::string> left = Names();
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{".tmp.mine.0", "entry"}));
}

}  // namespace
}  // namespace ctab
