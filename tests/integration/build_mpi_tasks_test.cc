// The MPI dispatcher (builder/distribute/mpi_build.h) on its own, with trivial
// tasks whose outputs and failures the test controls: outputs arrive by
// task across many chunks, a failed task is reassigned, a task that always
// fails ends the run on every rank without a hang, and the config broadcast.
// Run under mpirun by ctest (tests/integration/CMakeLists.txt) with 1 and
// 3 ranks; every test is collective (all ranks run it), assertions come
// after the collective calls so that a failure cannot desynchronize ranks.
#include <gtest/gtest.h>
#include <mpi.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "builder/distribute/mpi_build.h"

namespace ctab {
namespace {

// Task k's output: 5k + 3 patterned bytes (task 0: empty), so that with
// 7-byte chunks most outputs span several messages and none is a multiple.
std::string Payload(uint32_t k) {
  if (k == 0) return std::string();
  std::string s(5 * k + 3, '\0');
  for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>('a' + (k * 7 + i) % 26);
  return s;
}

constexpr int64_t kTinyChunk = 7;

// A directory every rank knows (rank 0 creates it; same machine only).
std::string SharedTempDir() {
  char path[256] = {0};
  if (MpiRank() == 0) {
    std::snprintf(path, sizeof path, "/tmp/ctab-mpi-test-XXXXXX");
    if (mkdtemp(path) == nullptr) path[0] = '\0';
  }
  MPI_Bcast(path, sizeof path, MPI_CHAR, 0, MPI_COMM_WORLD);
  return path;
}

TEST(MpiTasks, OutputsArriveByTaskAcrossChunks) {
  for (uint32_t n : {0u, 1u, 11u}) {
    SCOPED_TRACE("tasks: " + std::to_string(n));
    MpiTaskOptions options;
    options.chunk_bytes = kTinyChunk;
    Result<std::vector<std::string>> r = RunMpiTasks(n, Payload, options);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (MpiRank() != 0) {
      EXPECT_TRUE(r->empty());
      continue;
    }
    ASSERT_EQ(r->size(), n);
    for (uint32_t k = 0; k < n; ++k) EXPECT_EQ((*r)[k], Payload(k)) << "task " << k;
  }
}

TEST(MpiTasks, AFailedTaskIsRecomputed) {
  const std::string dir = SharedTempDir();
  ASSERT_FALSE(dir.empty());
  const std::string marker = dir + "/failed-once";
  std::vector<std::string> log;
  MpiTaskOptions options;
  options.chunk_bytes = kTinyChunk;
  options.log = [&log](const std::string& line) { log.push_back(line); };
  // Whichever rank first computes task 3 fails it (mkdir is atomic).
  auto compute = [&marker](uint32_t k) -> Result<std::string> {
    if (k == 3 && mkdir(marker.c_str(), 0755) == 0) return Status::IoError("injected failure");
    return Payload(k);
  };
  Result<std::vector<std::string>> r = RunMpiTasks(6, compute, options);
  MPI_Barrier(MPI_COMM_WORLD);
  if (MpiRank() == 0) {
    rmdir(marker.c_str());
    rmdir(dir.c_str());
  }
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  if (MpiRank() != 0) return;
  ASSERT_EQ(r->size(), 6u);
  for (uint32_t k = 0; k < 6; ++k) EXPECT_EQ((*r)[k], Payload(k));
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("task 3: attempt 1 on rank"), std::string::npos) << log[0];
  EXPECT_NE(log[0].find("injected failure"), std::string::npos) << log[0];
  EXPECT_NE(log[0].find("recomputing it (attempt 2 of 3)"), std::string::npos) << log[0];
}

TEST(MpiTasks, ATaskThatAlwaysFailsEndsTheRunOnEveryRank) {
  MpiTaskOptions options;
  options.log = [](const std::string&) {};
  auto compute = [](uint32_t k) -> Result<std::string> {
    if (k == 2) return Status::IoError("always broken");
    return Payload(k);
  };
  // If rank 0 left a worker waiting, this call (or the next test's) would
  // never return on that rank and ctest's timeout would fail the test.
  Result<std::vector<std::string>> r = RunMpiTasks(5, compute, options);
  if (MpiRank() != 0) {
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return;
  }
  ASSERT_FALSE(r.ok());
  const std::string& m = r.status().message();
  EXPECT_NE(m.find("task 2 failed 3 times, giving up"), std::string::npos) << m;
  for (const char* a : {"attempt 1 on rank", "attempt 2 on rank", "attempt 3 on rank"}) {
    EXPECT_NE(m.find(a), std::string::npos) << m;
  }
  EXPECT_NE(m.find("always broken"), std::string::npos) << m;
}

TEST(MpiTasks, ConfigBroadcastReachesEveryRank) {
  const std::string dir = SharedTempDir();
  ASSERT_FALSE(dir.empty());
  const std::string path = dir + "/cell.yaml";
  const std::string text = "cell: broadcast\n" + std::string(1000, '#') + "\n";
  if (MpiRank() == 0) {
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  Result<std::string> got = MpiBroadcastFile(path);
  Result<std::string> missing = MpiBroadcastFile(dir + "/missing.yaml");
  MPI_Barrier(MPI_COMM_WORLD);
  if (MpiRank() == 0) {
    unlink(path.c_str());
    rmdir(dir.c_str());
  }
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_EQ(got.value(), text);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("missing.yaml"), std::string::npos);
}

}  // namespace
}  // namespace ctab

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  ::testing::InitGoogleTest(&argc, argv);
  if (ctab::MpiRank() != 0) {
    // One report, from rank 0; the exit code below still counts every rank.
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  int rc = RUN_ALL_TESTS();
  int worst = 0;
  MPI_Allreduce(&rc, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return worst;
}
