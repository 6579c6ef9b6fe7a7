// Runs `ctab-build report` on a small cell (two_delta at 8 cells per axis)
// and checks the CSV: one row per layout and threshold, no layout loses a
// 6D cell, t = 0 layouts mark exactly the 6D cells, clustering adds cells as
// t grows and slices do not increase with t; the PNGs exist.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Row {
  std::map<std::string, std::string> v;
  uint64_t U(const std::string& k) const { return std::stoull(v.at(k)); }
};

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/ctab_report_test_XXXXXX";
    dir_ = mkdtemp(tmpl);
    std::string yaml = ReadFile(std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml");
    const std::string from = "cells: [16, 16, 16]";
    const size_t at = yaml.find(from);
    ASSERT_NE(at, std::string::npos);
    yaml.replace(at, from.size(), "cells: [8, 8, 8]");
    std::ofstream(dir_ + "/small.yaml") << yaml;
    const std::string cmd = std::string(CTAB_BINARY_DIR) + "/builder/tools/ctab-build report " +
                            dir_ + "/small.yaml --out " + dir_ + "/out > " + dir_ +
                            "/stdout.txt 2>&1";
    exit_code_ = std::system(cmd.c_str());
    std::istringstream csv(ReadFile(dir_ + "/out/report.csv"));
    std::string line, header;
    std::getline(csv, header);
    std::vector<std::string> keys;
    {
      std::stringstream h(header);
      for (std::string k; std::getline(h, k, ',');) keys.push_back(k);
    }
    while (std::getline(csv, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::stringstream l(line);
      Row r;
      size_t k = 0;
      for (std::string f; std::getline(l, f, ',') && k < keys.size(); ++k) r.v[keys[k]] = f;
      rows_.push_back(r);
    }
  }
  static void TearDownTestSuite() {
    const std::string cmd = "rm -rf '" + dir_ + "'";
    (void)std::system(cmd.c_str());
  }
  const Row* Find(const std::string& layout, const std::string& split, uint32_t t) const {
    for (const Row& r : rows_) {
      if (r.v.at("layout") == layout && r.v.at("split") == split && r.U("threshold") == t)
        return &r;
    }
    return nullptr;
  }
  static std::string dir_;
  static int exit_code_;
  static std::vector<Row> rows_;
};
std::string ReportTest::dir_;
int ReportTest::exit_code_ = -1;
std::vector<Row> ReportTest::rows_;

constexpr uint32_t kT[] = {0, 5, 10, 25, 50, 100, 150};

TEST_F(ReportTest, ExitsZeroAndWritesEveryRow) {
  EXPECT_EQ(exit_code_, 0) << ReadFile(dir_ + "/stdout.txt");
  ASSERT_EQ(rows_.size(), 2u + 2u * 7u);
  EXPECT_NE(Find("6d", "-", 0), nullptr);
  EXPECT_NE(Find("5d", "z'", 0), nullptr);
  for (uint32_t t : kT) {
    EXPECT_NE(Find("4d", "zz'", t), nullptr) << t;
    EXPECT_NE(Find("4d", "yy'", t), nullptr) << t;
  }
}

TEST_F(ReportTest, NoLayoutLosesACellAndLosslessOnesMatch6D) {
  ASSERT_FALSE(rows_.empty());
  const Row* six = Find("6d", "-", 0);
  ASSERT_NE(six, nullptr);
  ASSERT_GT(six->U("colliding_cells"), 0u);
  for (const Row& r : rows_) {
    EXPECT_EQ(r.U("lost_cells"), 0u) << r.v.at("layout") << r.v.at("split") << r.v.at("threshold");
    if (r.U("threshold") == 0) {
      EXPECT_EQ(r.U("colliding_cells"), six->U("colliding_cells"))
          << r.v.at("layout") << r.v.at("split");
      EXPECT_EQ(r.U("added_decoded"), 0u);
    } else {
      EXPECT_EQ(r.U("colliding_cells"), six->U("colliding_cells") + r.U("added_decoded"));
    }
  }
}

TEST_F(ReportTest, ClusteringAddsCellsAndRemovesSlicesAsTGrows) {
  for (const char* split : {"zz'", "yy'"}) {
    const Row* t0 = Find("4d", split, 0);
    const Row* t150 = Find("4d", split, 150);
    ASSERT_NE(t0, nullptr);
    ASSERT_NE(t150, nullptr);
    EXPECT_GT(t150->U("added_decoded"), 0u) << split;
    EXPECT_LT(t150->U("slices"), t0->U("slices")) << split;
    uint64_t prev_added = 0, prev_slices = ~0ull;
    for (uint32_t t : kT) {
      const Row* r = Find("4d", split, t);
      ASSERT_NE(r, nullptr);
      EXPECT_GE(r->U("added_decoded"), prev_added) << split << " t=" << t;
      EXPECT_LE(r->U("slices"), prev_slices) << split << " t=" << t;
      prev_added = r->U("added_decoded");
      prev_slices = r->U("slices");
    }
  }
}

// The report derives t > 0 tables from the t = 0 one; a full build for each
// t must give the same rows (all columns but the build time).
TEST_F(ReportTest, DerivedThresholdsMatchFullRebuilds) {
  const std::string cmd = std::string(CTAB_BINARY_DIR) + "/builder/tools/ctab-build report " +
                          dir_ + "/small.yaml --compressor none --rebuild-each --out " + dir_ +
                          "/each > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  auto strip = [](const std::string& csv) {
    std::istringstream in(csv);
    std::string out;
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line[0] == '#') continue;
      out += line.substr(0, line.rfind(',')) + "\n";  // drop build_seconds
    }
    return out;
  };
  const std::string derived = strip(ReadFile(dir_ + "/out/report.csv"));
  ASSERT_FALSE(derived.empty());
  EXPECT_EQ(derived, strip(ReadFile(dir_ + "/each/report.csv")));
}

// Format version 2 codes nearly every slice by rows (the cell is mostly
// orthogonally convex), and pair_B is exactly the version 2 sections'
// bytes (schemas/table_format.md): codes, levels, slice ids, bitmap
// slices, row fields, each padded to 64 bytes, minus the 64 bytes the
// pair's ROW_SLICES guard word still takes when its nodes are removed.
TEST_F(ReportTest, MostSlicesAreRowCodedAndPairBytesAreTheV2Sections) {
  auto pad = [](uint64_t b) { return (b + 63) / 64 * 64; };
  for (const char* split : {"zz'", "yy'"}) {
    for (uint32_t t : kT) {
      const Row* r = Find("4d", split, t);
      ASSERT_NE(r, nullptr);
      const uint64_t s = r->U("slices"), rc = r->U("row_coded_slices"), n = r->U("codes");
      EXPECT_LE(rc, s) << split << " t=" << t;
      if (std::string(split) != "zz'") continue;
      // zz' slices are nearly all orthogonally convex (yy' ones much less
      // so on this coarse grid: about 37 % are row-coded).
      if (t == 0) {
        EXPECT_GT(rc * 10, s * 9);  // > 90 % row-coded
      }
      // zz' of the 8-cell config: 8 x 8 slices, 1 word a bitmap, 6-bit row fields.
      ASSERT_EQ(r->U("slice_cells"), 64u);
      const uint64_t id_width = s <= 256 ? 1 : s <= 65536 ? 2 : 4;
      const uint64_t want = pad(8 * n) + pad(n) + pad(id_width * n) + pad(8 * (s - rc)) +
                            pad(8 * ((rc * 8 * 6 + 63) / 64 + 1)) - 64;
      EXPECT_EQ(r->U("pair_bytes"), want) << split << " t=" << t;
    }
  }
}

TEST_F(ReportTest, WritesPngs) {
  for (const char* f : {"fig5.png", "slices_zz.png", "slices_yy.png"}) {
    const std::string png = ReadFile(dir_ + "/out/" + f);
    ASSERT_GT(png.size(), 8u) << f;
    EXPECT_EQ(png.substr(1, 3), "PNG") << f;
  }
}

}  // namespace
