// The set-up the DDS tests on loopback share: this build's binaries (for
// ChildProcess), a domain id per test, a scratch directory per process and
// test, and polling a condition with a timeout. The discovery tag and the
// loopback config are in test_tables.h (UseProcessTag, LoopbackConfig).
#ifndef CTAB_TESTS_DDS_LOOPBACK_ENV_H_
#define CTAB_TESTS_DDS_LOOPBACK_ENV_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

namespace ctab::dds::testing {

// A binary of this build, e.g. Bin("runtime/tools/ctab").
inline std::string Bin(const char* rel) { return std::string(CTAB_BINARY_DIR) + "/" + rel; }

// Polls cond every 10 ms until true or timeout; cond's value at the end.
template <typename F>
bool WaitFor(F cond, std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return cond();
}

// The running test's name.
inline std::string TestName() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

// The domain id `domains` gives the running test (distinct within a
// binary); -1 and a failure asking for one if it has none.
inline int TestDomain(const std::map<std::string, int>& domains) {
  const auto it = domains.find(TestName());
  if (it == domains.end()) {
    ADD_FAILURE() << "give " << TestName() << " a domain id";
    return -1;
  }
  return it->second;
}

// An empty scratch directory <temp>/<prefix>_<pid>, with _<test name>
// appended if per_test; whatever an earlier run left there is removed.
inline std::filesystem::path ScratchDir(const std::string& prefix, bool per_test = true) {
  namespace fs = std::filesystem;
  std::string name = prefix;
  name.append("_").append(std::to_string(::getpid()));
  if (per_test) name.append("_").append(TestName());
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_LOOPBACK_ENV_H_
