// `ctab-build verify` on three-valued tables, the binary as a process: a
// table built with --cells three answers every point query exactly (FP 0,
// FN 0 on uniform and boundary queries, no missed motion) and verify says
// how many queries the exact model answered; a table whose colliding set
// wrongly holds cells with free configurations is caught (FP > 0, exit 1),
// and so is one whose not-free set lost its cells (FN > 0, exit 1). The
// broken tables are real files: the content is edited and written by the
// writer, so every checksum and the content hash are right and only the
// comparison with the exact model can tell.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "tests/builder/tools/cli_run.h"
#include "builder/config/cell_config.h"
#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "common/format/table_writer.h"

namespace ctab {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::ShellQuote;

const std::string kConfig = std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml";

// The number after `label` on the line starting with `line_prefix`, or -1.
long long Figure(const std::string& out, const std::string& line_prefix, const std::string& label) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(line_prefix, 0) != 0) continue;
    std::smatch m;
    if (std::regex_search(line, m, std::regex(label + " ([0-9]+)"))) return std::stoll(m[1]);
  }
  return -1;
}

class VerifyCliTest : public testing::CtabBuildCliTest {
 protected:
  CliRun Verify(const std::string& table) {
    return Run("verify " + ShellQuote(kConfig) + " " + ShellQuote(table) +
               " --samples 20000 --boundary 2000 --motions 200 --steps 200");
  }

  // The three-valued content of two_delta as `ctab-build build --cells
  // three` makes it.
  static TableContent ThreeValued() {
    Result<CellConfig> config = LoadCellConfig(kConfig);
    EXPECT_TRUE(config.ok()) << config.status().ToString();
    BuildOptions o;
    o.table = config->table;
    o.threads = 2;
    Result<TableContent> built = BuildTable(*config, o);
    EXPECT_TRUE(built.ok()) << built.status().ToString();
    TableContent content = std::move(built).value();
    EXPECT_TRUE(MakeThreeValued(*config, 2, &content).ok());
    return content;
  }
};

TEST_F(VerifyCliTest, ThreeValuedTableHasNoFalsePositivesOrNegatives) {
  const std::string table = (dir_ / "three.ctab").string();
  const CliRun build = Run("build " + ShellQuote(kConfig) + " -o " + ShellQuote(table) + " --cells three --quiet");
  ASSERT_EQ(build.status, 0) << build.err;
  const CliRun r = Verify(table);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("cells:    three-valued"), std::string::npos) << r.out;
  EXPECT_EQ(Figure(r.out, "uniform:", "FP"), 0) << r.out;
  EXPECT_EQ(Figure(r.out, "uniform:", "FN"), 0) << r.out;
  EXPECT_GT(Figure(r.out, "uniform:", "TP"), 0) << r.out;
  EXPECT_EQ(Figure(r.out, "boundary:", "FN"), 0) << r.out;
  EXPECT_EQ(Figure(r.out, "          their free sides", "FP"), 0) << r.out;
  EXPECT_EQ(Figure(r.out, "motions:", "free\\)"), 0) << r.out;
  // Some queries needed the exact model, and every boundary query did
  // (two_delta has no tools, so no cell is proven colliding).
  EXPECT_GT(Figure(r.out, "exact:", "uniform"), 0) << r.out;
  EXPECT_EQ(Figure(r.out, "exact:", "boundary"), 4000) << r.out;
  EXPECT_NE(r.out.find("result:   PASS"), std::string::npos) << r.out;
}

TEST_F(VerifyCliTest, TwoValuedTableKeepsItsFalseAlarmsAndPasses) {
  const std::string table = (dir_ / "two.ctab").string();
  const CliRun build =
      Run("build " + ShellQuote(kConfig) + " -o " + ShellQuote(table) + " --cells two --quiet");
  ASSERT_EQ(build.status, 0) << build.err;
  const CliRun r = Verify(table);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("cells:    two-valued"), std::string::npos) << r.out;
  EXPECT_GT(Figure(r.out, "uniform:", "FP"), 0) << r.out;  // conservative, allowed
  EXPECT_EQ(Figure(r.out, "uniform:", "FN"), 0) << r.out;
  EXPECT_EQ(r.out.find("exact:"), std::string::npos) << r.out;
}

TEST_F(VerifyCliTest, CollidingSetHoldingFreeCellsIsCaught) {
  // Every not-free cell claimed colliding: the boundary cells, which hold
  // free configurations, now answer "collision" without the exact model.
  TableContent content = ThreeValued();
  ASSERT_EQ(content.colliding.size(), content.pairs.size());
  for (size_t k = 0; k < content.pairs.size(); ++k) content.colliding[k] = content.pairs[k];
  const std::string table = (dir_ / "broken.ctab").string();
  ASSERT_TRUE(WriteTable(content, table).ok());
  const CliRun r = Verify(table);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_GT(Figure(r.out, "uniform:", "FP"), 0) << r.out;
  EXPECT_EQ(Figure(r.out, "uniform:", "FN"), 0) << r.out;
  EXPECT_GT(Figure(r.out, "          their free sides", "FP"), 0) << r.out;
  EXPECT_NE(r.out.find("FALSE POSITIVE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("result:   FAIL (false positives on a three-valued table)"),
            std::string::npos)
      << r.out;
}

TEST_F(VerifyCliTest, NotFreeSetLosingCellsIsCaught) {
  // The not-free set cut down to the colliding set (empty for two_delta,
  // which has no tools): every boundary cell is now answered free.
  TableContent content = ThreeValued();
  for (size_t k = 0; k < content.pairs.size(); ++k) content.pairs[k] = content.colliding[k];
  const std::string table = (dir_ / "broken.ctab").string();
  ASSERT_TRUE(WriteTable(content, table).ok());
  const CliRun r = Verify(table);
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_GT(Figure(r.out, "uniform:", "FN"), 0) << r.out;
  EXPECT_NE(r.out.find("FALSE NEGATIVE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("result:   FAIL (false negatives)"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace ctab
