// The batch manifest: the shipped example resolves into its six tables,
// overrides change only what they name (aliases in the base stay intact),
// and every bad input is refused with the manifest's file, line and key.
#include "builder/batch/manifest.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "builder/batch/table_key.h"

namespace ctab {
namespace {

const std::string kConfigs = std::string(CTAB_SOURCE_DIR) + "/configs";

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Result<Manifest> Parse(const std::string& text) { return ParseManifest(text, "m.yaml", kConfigs); }

// The error message of a manifest that must be refused.
std::string ErrorOf(const std::string& text) {
  Result<Manifest> m = Parse(text);
  EXPECT_FALSE(m.ok()) << text;
  return m.ok() ? std::string() : m.status().message();
}

TEST(Manifest, ShippedLineResolvesIntoSixTables) {
  Result<Manifest> m = LoadManifest(kConfigs + "/lines/packing_line.yaml");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->line, "packing_line");
  ASSERT_EQ(m->tables.size(), 6u);
  const char* expected[6][2] = {{"infeed", "suction"},  {"infeed", "gripper"},
                                {"pick", "gripper"},    {"pick", "wide_gripper"},
                                {"outfeed", "suction"}, {"outfeed", "gripper"}};
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(m->tables[i].cell, expected[i][0]);
    EXPECT_EQ(m->tables[i].variant, expected[i][1]);
    EXPECT_EQ(m->tables[i].config.cell, expected[i][0]);
    // The invariant of manifest.h: config is what resolved_yaml parses to.
    Result<CellConfig> again = ParseCellConfig(m->tables[i].resolved_yaml, "again");
    ASSERT_TRUE(again.ok()) << again.status().ToString();
    EXPECT_EQ(ConfigHash(again.value()), ConfigHash(m->tables[i].config));
  }
  // infeed and outfeed differ only in name, and the name is in the key.
  EXPECT_NE(ConfigHash(m->tables[0].config), ConfigHash(m->tables[4].config));
  const RobotConfig& left = m->tables[1].config.robots[0];
  ASSERT_EQ(left.tools.size(), 1u);
  EXPECT_DOUBLE_EQ(left.tools[0].half_extents[0], 0.07);
}

TEST(Manifest, PlainVariantIsTheFileItself) {
  Result<Manifest> m = Parse("cells:\n  - config: two_delta.yaml\n");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->tables.size(), 1u);
  EXPECT_TRUE(m->tables[0].plain);
  EXPECT_EQ(m->tables[0].variant, "default");
  EXPECT_EQ(m->tables[0].resolved_yaml, ReadText(kConfigs + "/two_delta.yaml"));
}

TEST(Manifest, OverrideOfOneRobotLeavesTheAliasedOthers) {
  // three_delta_line aliases one gripper (&gripper) for a, b and c: a new
  // tool for `a` must not reach b or c through the alias.
  Result<Manifest> m = Parse(
      "cells:\n"
      "  - config: three_delta_line.yaml\n"
      "    variants:\n"
      "      - name: a_only\n"
      "        tools: {a: [{center: [0, 0, -0.01], half_extents: [0.01, 0.01, 0.01]}]}\n"
      "      - name: none_on_b\n"
      "        tools: {b: []}\n"
      "      - name: base\n");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  const auto& a_only = m->tables[0].config.robots;
  EXPECT_DOUBLE_EQ(a_only[0].tools[0].half_extents[0], 0.01);
  EXPECT_DOUBLE_EQ(a_only[1].tools[0].half_extents[0], 0.07);
  EXPECT_DOUBLE_EQ(a_only[2].tools[0].half_extents[0], 0.07);
  const auto& none_on_b = m->tables[1].config.robots;
  EXPECT_EQ(none_on_b[0].tools.size(), 1u);
  EXPECT_TRUE(none_on_b[1].tools.empty());
  EXPECT_EQ(none_on_b[2].tools.size(), 1u);
  EXPECT_TRUE(m->tables[2].plain);
}

TEST(Manifest, TableOverrideMergesKeyByKey) {
  Result<Manifest> m = Parse(
      "cells:\n"
      "  - config: two_delta.yaml\n"
      "    variants:\n"
      "      - {name: t25, table: {threshold: 25}}\n"
      "      - {name: five, table: {layout: 5d}, grid: {cells: [8, 8, 8]}}\n");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->tables[0].config.table.threshold, 25u);
  EXPECT_EQ(m->tables[0].config.table.layout, Layout::k4D);
  EXPECT_EQ(m->tables[1].config.table.layout, Layout::k5D);
  EXPECT_EQ(m->tables[1].config.grid[0], 8u);
}

struct BadCase {
  const char* name;
  const char* text;
  const char* expected;  // a substring of the message
};

class BadManifest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadManifest, IsRefusedWithFileLineAndKey) {
  const std::string message = ErrorOf(GetParam().text);
  EXPECT_NE(message.find(GetParam().expected), std::string::npos) << message;
}

const BadCase kBadCases[] = {
    {"Empty", "", "m.yaml:1: (document): empty manifest"},
    {"Syntax", "cells: [\n", "m.yaml:2: (document): YAML syntax error"},
    {"NotAMapping", "- a\n", "m.yaml:1: (document): must be a mapping with keys line, cells"},
    {"UnknownTopKey", "cells: []\ncels: 1\n", "m.yaml:2: cels: unknown key 'cels'"},
    {"MissingCells", "line: x\n", "m.yaml:1: cells: missing required key"},
    {"EmptyCells", "cells: []\n", "m.yaml:1: cells: must be a non-empty list"},
    {"BadLineName", "line: a b\ncells: []\n", "m.yaml:1: line: must match"},
    {"DuplicateKey", "cells:\n  - config: two_delta.yaml\n    config: two_delta.yaml\n",
     "m.yaml:3: cells[0].config: duplicate key (first at line 2)"},
    {"NoConfig", "cells:\n  - cell: x\n", "m.yaml:2: cells[0].config: missing required key"},
    {"MissingFile", "cells:\n  - config: nope.yaml\n", "m.yaml:2: cells[0].config: "},
    {"VariantsNotAList", "cells:\n  - config: two_delta.yaml\n    variants: 3\n",
     "m.yaml:3: cells[0].variants: must be a non-empty list"},
    {"VariantWithoutName", "cells:\n  - config: two_delta.yaml\n    variants:\n      - grid: {}\n",
     "m.yaml:4: cells[0].variants[0].name: missing required key"},
    {"BadVariantName", "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: \"a/b\"\n",
     "m.yaml:4: cells[0].variants[0].name: must match [A-Za-z0-9_.-]+"},
    {"DuplicateVariant",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n      - name: a\n",
     "m.yaml:5: cells[0]: cell 'two_delta' variant 'a' is listed twice (also m.yaml:4)"},
    {"UnknownVariantKey",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n        tool: []\n",
     "m.yaml:5: cells[0].variants[0].tool: unknown key 'tool'"},
    {"UnknownRobot",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n"
     "        tools:\n          middle: []\n",
     "m.yaml:6: cells[0].variants[0].tools.middle: no robot named 'middle'"},
    {"ToolsNotAMapping",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n        tools: [1]\n",
     "m.yaml:5: cells[0].variants[0].tools: must be a mapping from robot name"},
    {"NegativeToolExtent",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n        tools:\n"
     "          left: [{center: [0, 0, 0], half_extents: [0.1, -0.1, 0.1]}]\n",
     "m.yaml:5: cells[0].variants[0]: the config with these overrides is invalid: "
     "robots[0].tools[0].half_extents[1]: must be > 0"},
    {"GridNotPowerOfTwo",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n"
     "        grid: {cells: [12, 16, 16]}\n",
     "m.yaml:5: cells[0].variants[0]: the config with these overrides is invalid: "
     "grid.cells[0]: must be a power of two"},
    {"BadLayout",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n"
     "        table: {layout: 3d}\n",
     "m.yaml:5: cells[0].variants[0]: the config with these overrides is invalid: table.layout"},
    {"UnknownTableKey",
     "cells:\n  - config: two_delta.yaml\n    variants:\n      - name: a\n"
     "        table: {treshold: 3}\n",
     "m.yaml:5: cells[0].variants[0]: the config with these overrides is invalid: "
     "table.treshold: unknown key"},
    {"OwnConfigWithOverrides",
     "cells:\n  - variants:\n      - name: a\n        config: two_delta.yaml\n"
     "        grid: {cells: [8, 8, 8]}\n",
     "m.yaml:5: cells[0].variants[0].grid: a variant with its own config takes no overrides"},
    {"OwnConfigOfAnotherCell",
     "cells:\n  - cell: other\n    variants:\n      - name: a\n        config: two_delta.yaml\n",
     "is for cell 'two_delta', not 'other'"},
    {"VariantWithoutAnyConfig", "cells:\n  - variants:\n      - name: a\n",
     "m.yaml:3: cells[0].variants[0]: no config"},
    {"TwoDocuments", "cells: []\n---\ncells: []\n", "more than one YAML document"},
    {"DeepNesting",
     "cells: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["
     "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["
     "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["
     "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[",
     "m.yaml:"},
};

INSTANTIATE_TEST_SUITE_P(All, BadManifest, ::testing::ValuesIn(kBadCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Manifest, BaseConfigErrorsKeepTheirOwnFileAndLine) {
  const std::string dir = ::testing::TempDir();
  std::string text = ReadText(kConfigs + "/two_delta.yaml");
  const size_t at = text.find("upper_arm: 0.350");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "upper_arm: -0.35");
  std::ofstream(dir + "/bad.yaml") << text;
  const std::string message =
      ParseManifest("cells:\n  - config: bad.yaml\n", "m.yaml", dir).status().message();
  EXPECT_NE(message.find("m.yaml:2: cells[0].config: "), std::string::npos) << message;
  EXPECT_NE(message.find("bad.yaml:20: robots[0].geometry.upper_arm: must be > 0"),
            std::string::npos)
      << message;
}

TEST(Manifest, TooManyVariants) {
  std::string text = "cells:\n  - config: two_delta.yaml\n    variants:\n";
  for (int i = 0; i <= static_cast<int>(kMaxVariantsPerCell); ++i) {
    text += "      - name: v" + std::to_string(i) + "\n";
  }
  EXPECT_NE(ErrorOf(text).find("at most 64 variants per cell, got 65"), std::string::npos);
}

TEST(Manifest, TooLarge) {
  const std::string text(kMaxManifestBytes + 1, '#');
  EXPECT_NE(ErrorOf(text).find("larger than"), std::string::npos);
}

TEST(TableKey, CoversWhatChangesTheBytesAndNothingElse) {
  Result<Manifest> m = Parse(
      "cells:\n"
      "  - config: two_delta.yaml\n"
      "    variants:\n"
      "      - {name: base}\n"
      "      - {name: explicit_split, table: {split: [z, \"z'\"]}}\n"
      "      - {name: t1, table: {threshold: 1}}\n"
      "      - {name: tool, tools: {right: [{center: [0, 0, 0], half_extents: [.01, .01, .01]}]}}\n"
      "      - {name: off, table: {symmetry: \"off\"}}\n");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  auto key = [&](size_t i, int threads) {
    BuildOptions o;
    o.table = m->tables[i].config.table;
    o.threads = threads;
    Result<uint64_t> k = TableKey(m->tables[i].config, o, true);
    EXPECT_TRUE(k.ok());
    return k.ok() ? k.value() : 0;
  };
  EXPECT_EQ(key(0, 0), key(0, 7));  // how it is built is not in the key
  EXPECT_EQ(key(0, 0), key(1, 0));  // the default split spelt out
  EXPECT_NE(key(0, 0), key(2, 0));
  EXPECT_NE(key(0, 0), key(3, 0));
  EXPECT_NE(key(0, 0), key(4, 0));
  EXPECT_EQ(TableFileName("infeed", 0x1234), "infeed-0000000000001234.ctab");
}

}  // namespace
}  // namespace ctab
