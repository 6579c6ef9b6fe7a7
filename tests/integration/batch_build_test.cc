// `ctab-build batch` as a process: the shipped line manifest, a second run
// that rebuilds nothing (every table file untouched, the command's own
// count and lines say unchanged), one changed variant rebuilt alone, shared
// keys built once, tables byte-identical to `ctab-build build` of their
// resolved configs, Ctrl-C mid-batch that keeps the finished tables and
// leaves no partial one, the catalogue's contents and `ctab-build
// catalogue`. How fast a second run is belongs to the benchmark
// (tests/bench/batch_bench.sh), not here: a loaded machine would make a
// timed assertion flaky.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "builder/batch/catalogue.h"
#include "tests/integration/build_test_util.h"

namespace ctab::testing {
namespace {

namespace fs = std::filesystem;

const std::string kShipped = std::string(CTAB_SOURCE_DIR) + "/configs/lines/packing_line.yaml";

Catalogue ReadCatalogueOrDie(const std::string& dir) {
  Result<Catalogue> c = ReadCatalogue(dir);
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return c.ok() ? c.value() : Catalogue{};
}

// Inode and modification time: an untouched file keeps both, while one
// written again (even with the same bytes: a temporary file renamed into
// place) gets a new inode.
struct FileStamp {
  ino_t inode = 0;
  int64_t mtime_ns = -1;
  bool operator==(const FileStamp&) const = default;
};

FileStamp StampOf(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {st.st_ino, int64_t{st.st_mtim.tv_sec} * 1000000000 + st.st_mtim.tv_nsec};
}

// A manifest of small two_delta cells (8 per axis: fast) in `dir`.
std::string SmallManifest(const TempDir& dir, const std::string& extra_variants) {
  WriteTwoDeltaConfig(dir.File("base.yaml"), 8);
  const std::string text =
      "line: test_line\n"
      "cells:\n"
      "  - cell: small\n"
      "    config: base.yaml\n"
      "    variants:\n"
      "      - name: bare\n"
      "      - name: cup\n"
      "        tools:\n"
      "          left: [{center: [0, 0, -0.02], half_extents: [0.03, 0.03, 0.02]}]\n" +
      extra_variants + "  - config: base.yaml\n";  // the plain file: cell two_delta
  WriteFileOrDie(dir.File("line.yaml"), text);
  return dir.File("line.yaml");
}

TEST(BatchBuild, ShippedLineBuildsVerifiesAndSkipsWhenUnchanged) {
  TempDir dir;
  const std::string out = dir.File("out");
  RunResult first = RunCtabBuild({"batch", kShipped, "-o", out, "--verify", "2000"}, dir.path());
  ASSERT_TRUE(first.exited && first.exit_code == 0) << Describe(first);
  EXPECT_NE(first.out.find("6 tables (6 distinct): 6 built, 0 unchanged, 0 failed"),
            std::string::npos)
      << first.out;
  const Catalogue c = ReadCatalogueOrDie(out);
  ASSERT_EQ(c.tables.size(), 6u);
  EXPECT_EQ(c.line, "packing_line");
  std::map<std::string, int> per_cell;
  for (const CatalogueEntry& e : c.tables) {
    ++per_cell[e.cell];
    EXPECT_EQ(e.file, e.cell + "-" + e.key + ".ctab");
    EXPECT_EQ(e.bytes, fs::file_size(out + "/" + e.file));
    EXPECT_EQ(e.layout, "4d zz'");
    EXPECT_EQ(e.build_time_unix, 1);  // SOURCE_DATE_EPOCH=1 (build_test_util.h)
    EXPECT_GT(e.build_seconds, 0);
    ASSERT_TRUE(e.verify.has_value()) << e.cell << "/" << e.variant;
    EXPECT_EQ(e.verify->samples, 2000u);
    EXPECT_EQ(e.verify->false_negatives(), 0u);
    EXPECT_TRUE(e.verify->pass);
    EXPECT_GT(e.verify->tp, 0u);
  }
  EXPECT_EQ(per_cell, (std::map<std::string, int>{{"infeed", 2}, {"pick", 2}, {"outfeed", 2}}));
  // Every file of the directory (tables, resolved configs), stamped.
  std::map<std::string, FileStamp> stamps;
  for (const auto& f : fs::directory_iterator(out)) {
    const std::string name = f.path().filename().string();
    if (name.rfind("catalogue.", 0) != 0) stamps[name] = StampOf(f.path().string());
  }
  ASSERT_EQ(stamps.size(), 12u);  // 6 tables, 6 resolved configs

  // The second run: nothing built. The command says so, per table and in
  // its count, and no table or config file was written again.
  RunResult second = RunCtabBuild({"batch", kShipped, "-o", out, "--verify", "2000"}, dir.path());
  ASSERT_TRUE(second.exited && second.exit_code == 0) << Describe(second);
  EXPECT_NE(second.out.find("6 tables (6 distinct): 0 built, 6 unchanged, 0 failed"),
            std::string::npos)
      << second.out;
  EXPECT_EQ(std::count_if(c.tables.begin(), c.tables.end(),
                          [&](const CatalogueEntry& e) {
                            return second.err.find(e.cell + "/" + e.variant + "  unchanged") !=
                                   std::string::npos;
                          }),
            6)
      << second.err;
  EXPECT_EQ(second.err.find("built in"), std::string::npos) << second.err;
  for (const auto& [file, stamp] : stamps) {
    EXPECT_TRUE(StampOf(out + "/" + file) == stamp) << file << " was written again";
  }
  // Same catalogue: the build figures are those of the builds, kept.
  EXPECT_EQ(CatalogueToJson(ReadCatalogueOrDie(out)), CatalogueToJson(c));

  // ctab-build catalogue: one row per entry, and the CSV view.
  RunResult shown = RunCtabBuild({"catalogue", out}, dir.path());
  ASSERT_TRUE(shown.exited && shown.exit_code == 0) << Describe(shown);
  EXPECT_EQ(std::count(shown.out.begin(), shown.out.end(), '\n'), 7) << shown.out;
  EXPECT_NE(shown.out.find("wide_gripper"), std::string::npos);
  EXPECT_NE(shown.out.find("PASS"), std::string::npos);
  EXPECT_EQ(ReadFileOrDie(out + "/catalogue.csv"), CatalogueToCsv(c));
}

TEST(BatchBuild, TablesAreThoseOfBuildingOneByOne) {
  TempDir dir;
  const std::string manifest = SmallManifest(dir, "");
  const std::string out = dir.File("out");
  RunResult r = RunCtabBuild({"batch", manifest, "-o", out, "--processes", "2"}, dir.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  const Catalogue c = ReadCatalogueOrDie(out);
  ASSERT_EQ(c.tables.size(), 3u);
  for (const CatalogueEntry& e : c.tables) {
    const std::string single = dir.File("single.ctab");
    RunResult b = RunCtabBuild({"build", out + "/" + e.config, "-o", single}, dir.path());
    ASSERT_TRUE(b.exited && b.exit_code == 0) << Describe(b);
    EXPECT_EQ(ReadFileOrDie(single), ReadFileOrDie(out + "/" + e.file)) << e.variant;
  }
  // The default batch (tables side by side, one thread each): the same.
  const std::string side = dir.File("side");
  r = RunCtabBuild({"batch", manifest, "-o", side}, dir.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  for (const CatalogueEntry& e : c.tables) {
    EXPECT_EQ(ReadFileOrDie(side + "/" + e.file), ReadFileOrDie(out + "/" + e.file)) << e.variant;
  }
  // The plain entry is the config file itself, built as it is.
  EXPECT_EQ(c.tables[2].cell, "two_delta");
  EXPECT_EQ(ReadFileOrDie(out + "/" + c.tables[2].config), ReadFileOrDie(dir.File("base.yaml")));
}

TEST(BatchBuild, ChangingOneVariantRebuildsExactlyThatTable) {
  TempDir dir;
  const std::string manifest = SmallManifest(dir, "");
  const std::string out = dir.File("out");
  RunResult r = RunCtabBuild({"batch", manifest, "-o", out}, dir.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  const Catalogue before = ReadCatalogueOrDie(out);
  ASSERT_EQ(before.tables.size(), 3u);
  std::string text = ReadFileOrDie(manifest);
  text.replace(text.find("0.03, 0.03, 0.02"), 16, "0.05, 0.05, 0.02");
  WriteFileOrDie(manifest, text);
  const FileStamp bare = StampOf(out + "/" + before.tables[0].file);
  r = RunCtabBuild({"batch", manifest, "-o", out}, dir.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_NE(r.out.find("3 tables (3 distinct): 1 built, 2 unchanged"), std::string::npos) << r.out;
  const Catalogue after = ReadCatalogueOrDie(out);
  ASSERT_EQ(after.tables.size(), 3u);
  EXPECT_EQ(after.tables[0].key, before.tables[0].key);
  EXPECT_NE(after.tables[1].key, before.tables[1].key);
  EXPECT_EQ(after.tables[2].key, before.tables[2].key);
  EXPECT_TRUE(StampOf(out + "/" + before.tables[0].file) == bare);

  r = RunCtabBuild({"batch", manifest, "-o", out, "--force"}, dir.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_NE(r.out.find("3 built, 0 unchanged"), std::string::npos) << r.out;
  // Rebuilt, the same bytes (the key's promise).
  EXPECT_EQ(ReadCatalogueOrDie(out).tables[1].bytes, after.tables[1].bytes);
}

TEST(BatchBuild, EntriesWithTheSameKeyAreBuiltOnce) {
  TempDir dir;
  const std::string manifest = SmallManifest(
      dir,
      "      - name: cup_again\n"
      "        tools:\n"
      "          left: [{center: [0, 0, -0.02], half_extents: [0.03, 0.03, 0.02]}]\n");
  const std::string out = dir.File("out");
  RunResult r = RunCtabBuild({"batch", manifest, "-o", out}, dir.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_NE(r.out.find("4 tables (3 distinct): 3 built"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("(also small/cup_again)"), std::string::npos) << r.err;
  const Catalogue c = ReadCatalogueOrDie(out);
  ASSERT_EQ(c.tables.size(), 4u);
  EXPECT_EQ(c.tables[1].variant, "cup");
  EXPECT_EQ(c.tables[2].variant, "cup_again");
  EXPECT_EQ(c.tables[1].file, c.tables[2].file);
}

TEST(BatchBuild, BadManifestIsRefusedWithItsLine) {
  TempDir dir;
  WriteFileOrDie(dir.File("m.yaml"), "cells:\n  - config: nowhere.yaml\n    colour: red\n");
  RunResult r = RunCtabBuild({"batch", dir.File("m.yaml"), "-o", dir.File("out")}, dir.path());
  ASSERT_TRUE(r.exited) << Describe(r);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("m.yaml:3: cells[0].colour: unknown key 'colour'"), std::string::npos)
      << r.err;
  EXPECT_FALSE(FileExists(dir.File("out")));
  r = RunCtabBuild({"batch"}, dir.path());
  EXPECT_EQ(r.exit_code, 2);
  r = RunCtabBuild({"batch", dir.File("m.yaml"), "--verify", "0"}, dir.path());
  EXPECT_EQ(r.exit_code, 2);
}

TEST(BatchBuild, CtrlCKeepsFinishedTablesAndNoPartialOne) {
  TempDir dir;
  // Five 16-per-axis tables (about a second each on one thread): the
  // interrupt lands after the first and before the last.
  WriteTwoDeltaConfig(dir.File("base.yaml"), 16);
  std::string text = "cells:\n  - config: base.yaml\n    variants:\n";
  for (int i = 0; i < 5; ++i) {
    text += "      - {name: t" + std::to_string(i) + ", table: {threshold: " + std::to_string(i) +
            "}}\n";
  }
  WriteFileOrDie(dir.File("m.yaml"), text);
  const std::string out = dir.File("out");
  Child child({CtabBuildPath(), "batch", dir.File("m.yaml"), "-o", out, "--threads", "1"},
              dir.path());
  ASSERT_TRUE(child.WaitForStderr("built in", 120)) << child.Stderr();
  child.Signal(SIGINT);
  // A bound on the test only (a batch that ignored Ctrl-C would hang it);
  // that the batch stopped early is what the table count below shows.
  RunResult r = child.Wait(120);
  ASSERT_FALSE(r.timed_out) << Describe(r);
  ASSERT_TRUE(r.exited) << Describe(r);
  EXPECT_EQ(r.exit_code, 130) << Describe(r);
  const Catalogue c = ReadCatalogueOrDie(out);
  ASSERT_GE(c.tables.size(), 1u);
  ASSERT_LT(c.tables.size(), 5u) << "the interrupt came too late to test anything";
  std::vector<std::string> listed;
  for (const CatalogueEntry& e : c.tables) {
    listed.push_back(e.file);
    EXPECT_EQ(fs::file_size(out + "/" + e.file), e.bytes);
  }
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "partial file " << name;
    if (entry.path().extension() == ".ctab") {
      EXPECT_NE(std::find(listed.begin(), listed.end(), name), listed.end()) << name;
    }
  }
  // The next run builds only what is missing.
  RunResult rest = RunCtabBuild({"batch", dir.File("m.yaml"), "-o", out}, dir.path());
  ASSERT_TRUE(rest.exited && rest.exit_code == 0) << Describe(rest);
  const std::string expect = std::to_string(5 - c.tables.size()) + " built, " +
                             std::to_string(c.tables.size()) + " unchanged";
  EXPECT_NE(rest.out.find(expect), std::string::npos) << rest.out;
}

// `mpirun -np N ctab-build batch --mpi`: the same tables, byte for byte,
// and the same catalogue (build times aside) as the in-process batch, with
// 2 ranks (one worker) and 3 (two workers, five shards a table); then a
// second MPI run that builds nothing, and a refused manifest that ends
// every rank. On this machine only: shared memory and loopback transports
// (as build_mpi_test).
TEST(BatchBuild, MpiRanksGiveTheInProcessTables) {
#ifndef CTAB_WITH_MPI
  GTEST_SKIP() << "ctab-build built without MPI";
#else
  if (!HaveMpirun()) GTEST_SKIP() << "mpirun not found on PATH";
  const std::vector<std::string> mpi_env = {
      "OMPI_MCA_btl=self,vader",
      "OMPI_MCA_btl_vader_single_copy_mechanism=none",
      "OMPI_MCA_btl_tcp_if_include=lo",
      "OMPI_MCA_oob_tcp_if_include=lo",
      "OMPI_MCA_rmaps_base_oversubscribe=1",
  };
  auto mpirun = [](int ranks, const std::vector<std::string>& args) {
    std::vector<std::string> argv = {"mpirun", "--oversubscribe",     "--allow-run-as-root",
                                     "-np",    std::to_string(ranks), CtabBuildPath()};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  };
  TempDir dir;
  const std::string manifest = SmallManifest(dir, "");
  const std::string ref = dir.File("ref");
  RunResult r = RunCtabBuild({"batch", manifest, "-o", ref, "--quiet"}, dir.path());
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  const Catalogue expected = ReadCatalogueOrDie(ref);
  ASSERT_EQ(expected.tables.size(), 3u);
  // Build times differ from run to run; everything else must not.
  auto without_times = [](Catalogue c) {
    for (CatalogueEntry& e : c.tables) e.build_seconds = 0;
    return CatalogueToJson(c);
  };

  struct Case {
    int ranks;
    std::vector<std::string> extra;
  };
  for (const Case& c : {Case{2, {}}, Case{3, {"--shards", "5"}}}) {
    SCOPED_TRACE(std::to_string(c.ranks) + " ranks");
    const std::string out = dir.File("mpi" + std::to_string(c.ranks));
    std::vector<std::string> args = {"batch", manifest, "-o", out, "--mpi", "--threads", "1"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    r = RunProcess(mpirun(c.ranks, args), dir.path(), mpi_env);
    ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
    EXPECT_NE(r.out.find("3 tables (3 distinct): 3 built, 0 unchanged, 0 failed"),
              std::string::npos)
        << r.out;
    const Catalogue got = ReadCatalogueOrDie(out);
    EXPECT_EQ(without_times(got), without_times(expected));
    for (const CatalogueEntry& e : expected.tables) {
      EXPECT_TRUE(ReadFileOrDie(out + "/" + e.file) == ReadFileOrDie(ref + "/" + e.file))
          << e.file << " differs from the in-process batch";
      EXPECT_EQ(ReadFileOrDie(out + "/" + e.config), ReadFileOrDie(ref + "/" + e.config));
    }
    // Only rank 0 writes: no file beyond the in-process batch's.
    std::vector<std::string> names, ref_names;
    for (const auto& f : fs::directory_iterator(out)) names.push_back(f.path().filename());
    for (const auto& f : fs::directory_iterator(ref)) ref_names.push_back(f.path().filename());
    std::sort(names.begin(), names.end());
    std::sort(ref_names.begin(), ref_names.end());
    EXPECT_EQ(names, ref_names);
  }

  // Unchanged under MPI too: every rank ends without a table to build.
  const std::string out = dir.File("mpi2");
  r = RunProcess(mpirun(2, {"batch", manifest, "-o", out, "--mpi"}), dir.path(), mpi_env);
  ASSERT_TRUE(r.exited && r.exit_code == 0) << Describe(r);
  EXPECT_NE(r.out.find("0 built, 3 unchanged"), std::string::npos) << r.out;

  // A manifest rank 0 refuses ends every rank, none left waiting.
  WriteFileOrDie(dir.File("bad.yaml"), "cells:\n  - config: base.yaml\n    colour: red\n");
  r = RunProcess(mpirun(2, {"batch", dir.File("bad.yaml"), "-o", dir.File("bad"), "--mpi"}),
                 dir.path(), mpi_env, 120);
  ASSERT_FALSE(r.timed_out) << Describe(r);
  EXPECT_TRUE(r.exited && r.exit_code == 1) << Describe(r);
  EXPECT_NE(r.err.find("unknown key 'colour'"), std::string::npos) << r.err;
#endif
}

}  // namespace
}  // namespace ctab::testing
