// Bad configs: each case breaks a valid config in one way and checks that
// ParseCellConfig rejects it with "<file>:<line>: <key path>: <message>",
// naming the right line (found by a marker in the broken text, not by
// asking the loader) and the right key path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "builder/config/reachability.h"

namespace ctab {
namespace {

// A valid two-robot cell. The second robot's workspace is written in block
// style so cases can target its lines without touching the first robot's.
const char kBase[] = R"(cell: test_cell
robots:
  - name: left
    kind: delta3
    geometry: &g
      base_radius: 0.200
      upper_arm: 0.350
      lower_arm: 0.800
      plate_radius: 0.060
      lower_arm_width: 0.100
      rod_radius: 0.012
    tools:
      - {center: [0, 0, -0.04], half_extents: [0.07, 0.07, 0.04]}
    mount: {position: [0, 0, 0], yaw_deg: 0}
    workspace: {min: [-0.40, -0.40, -0.80], max: [0.40, 0.40, -0.55]}
  - name: right
    kind: delta3
    geometry: *g
    mount: {position: [0.70, 0, 0], yaw_deg: 90}
    workspace:
      min: [-0.30, -0.30, -0.80]
      max: [0.30, 0.30, -0.55]
grid:
  cells: [8, 8, 8]
table:
  layout: 4d
  threshold: 0
  symmetry: auto
pairs: auto
)";

constexpr char kSource[] = "bad.yaml";

struct BadCase {
  const char* name;
  const char* find;     // substring of kBase to replace (first occurrence); null: all of it
  const char* replace;  // its replacement
  const char* line_of;  // the error's line is the first line of the result containing this
  const char* path;     // expected key path
  const char* message;  // expected substring of the message
};

std::string NineTools() {
  std::string s = "    tools:\n";
  for (int i = 0; i < 9; ++i)
    s += "      - {center: [0, 0, 0], half_extents: [0.01, 0.01, 0.01]}\n";
  return s;
}

const std::string kNineTools = NineTools();

const BadCase kCases[] = {
    {"UnknownTopKey", "pairs: auto", "pairs: auto\ncolour: red", "colour", "colour",
     "unknown key 'colour'"},
    {"UnknownNestedKey", "      rod_radius: 0.012\n",
     "      rod_radius: 0.012\n      rod_radus: 0.01\n", "rod_radus",
     "robots[0].geometry.rod_radus", "unknown key"},
    {"MisspeltKeyGetsHint", "upper_arm: 0.350", "uper_arm: 0.350", "uper_arm",
     "robots[0].geometry.uper_arm", "did you mean 'upper_arm'?"},
    {"UnknownMountKey", "yaw_deg: 90}", "yaw_deg: 90, pitch: 3}", "pitch", "robots[1].mount.pitch",
     "unknown key"},
    {"MergeKeyRejected", "    geometry: *g\n", "    geometry: {<<: *g}\n", "<<",
     "robots[1].geometry.<<", "merge keys are not supported"},
    {"DuplicateKey", "  threshold: 0\n", "  threshold: 0\n  threshold: 1\n", "threshold: 1",
     "table.threshold", "duplicate key"},
    {"MissingTopKey", "grid:\n  cells: [8, 8, 8]\n", "", "cell: test_cell", "grid",
     "missing required key"},
    {"MissingRobotKey", "    kind: delta3\n    geometry: *g\n", "    geometry: *g\n", "name: right",
     "robots[1].kind", "missing required key"},
    {"MissingWorkspaceMax", "      max: [0.30, 0.30, -0.55]\n", "", "min: [-0.30",
     "robots[1].workspace.max", "missing required key"},
    {"NegativeLength", "upper_arm: 0.350", "upper_arm: -0.350", "upper_arm",
     "robots[0].geometry.upper_arm", "must be > 0"},
    {"ZeroLengthInSecondRobot", "    geometry: *g\n",
     "    geometry: {base_radius: 0.2, upper_arm: 0.35, lower_arm: 0.8, plate_radius: 0.06,\n"
     "               lower_arm_width: 0, rod_radius: 0.012}\n",
     "lower_arm_width: 0,", "robots[1].geometry.lower_arm_width", "must be > 0"},
    {"NaN", "plate_radius: 0.060", "plate_radius: .nan", "plate_radius",
     "robots[0].geometry.plate_radius", "must be finite"},
    {"Infinity", "min: [-0.30, -0.30, -0.80]", "min: [-0.30, -.inf, -0.80]", "min: [-0.30",
     "robots[1].workspace.min[1]", "must be finite"},
    {"NotANumber", "base_radius: 0.200", "base_radius: abc", "base_radius",
     "robots[0].geometry.base_radius", "must be a number"},
    {"QuotedNumber", "base_radius: 0.200", "base_radius: \"0.200\"", "base_radius",
     "robots[0].geometry.base_radius", "quoted string"},
    {"NumberOutOfRange", "yaw_deg: 90}", "yaw_deg: 1e999}", "yaw_deg: 1e999",
     "robots[1].mount.yaw_deg", "out of range"},
    {"ListForNumber", "rod_radius: 0.012", "rod_radius: [0.012]", "rod_radius",
     "robots[0].geometry.rod_radius", "must be a number"},
    {"LowerArmNotLonger", "lower_arm: 0.800", "lower_arm: 0.350",
     "lower_arm:", "robots[0].geometry.lower_arm", "must be > upper_arm"},
    {"RodTooThick", "rod_radius: 0.012", "rod_radius: 0.050", "rod_radius",
     "robots[0].geometry.rod_radius", "must be < lower_arm_width / 2"},
    {"DuplicateNames", "name: right", "name: left",
     "name: left\n    kind: delta3\n    geometry: *g", "robots[1].name",
     "duplicate robot name 'left'"},
    {"BadNameChars", "name: right", "name: right arm", "right arm", "robots[1].name",
     "must match [A-Za-z0-9_.-]+"},
    {"BadCellName", "cell: test_cell", "cell: \"test/cell\"", "cell:", "cell", "must match"},
    {"OneRobot",
     "  - name: right\n    kind: delta3\n    geometry: *g\n    mount: {position: [0.70, 0, 0], "
     "yaw_deg: 90}\n"
     "    workspace:\n      min: [-0.30, -0.30, -0.80]\n      max: [0.30, 0.30, -0.55]\n",
     "", "robots:", "robots", "at least 2 robots"},
    {"RobotsNotAList", nullptr, "cell: c\nrobots: two\ngrid: {cells: [2, 2, 2]}\n",
     "robots:", "robots", "must be a list"},
    {"UnknownKind", "    kind: delta3\n    geometry: *g", "    kind: scara\n    geometry: *g",
     "scara", "robots[1].kind", "unknown robot kind 'scara'"},
    {"GridNotPowerOfTwo", "cells: [8, 8, 8]", "cells: [8, 12, 8]", "cells:", "grid.cells[1]",
     "power of two"},
    {"Grid2048", "cells: [8, 8, 8]", "cells: [8, 8, 2048]", "cells:", "grid.cells[2]",
     "power of two"},
    {"GridOne", "cells: [8, 8, 8]", "cells: [1, 8, 8]", "cells:", "grid.cells[0]", "2..1024"},
    {"GridFractional", "cells: [8, 8, 8]", "cells: [8, 8.0, 8]", "cells:", "grid.cells[1]",
     "must be an integer"},
    {"GridTwoCounts", "cells: [8, 8, 8]", "cells: [8, 8]", "cells:", "grid.cells", "list of 3"},
    {"MinNotBelowMax", "max: [0.30, 0.30, -0.55]", "max: [0.30, 0.30, -0.80]", "max: [0.30",
     "robots[1].workspace.max[2]", "must be > min[2]"},
    {"WorkspaceWrongLength", "min: [-0.30, -0.30, -0.80]", "min: [-0.30, -0.30]", "min: [-0.30",
     "robots[1].workspace.min", "list of 3 numbers"},
    {"UnreachableCorner", "    workspace:\n      min: [-0.30, -0.30, -0.80]",
     "    workspace:\n      min: [-0.30, -0.30, -1.20]",
     "    workspace:\n      min: [-0.30, -0.30, -1.20]", "robots[1].workspace",
     "point (-0.300, -0.300, -1.200) is not reachable (arm"},
    // Corners reachable, centre of the top face not (too close to the base:
    // |P - A| < lower_arm - upper_arm there). Only the grid-corner check sees it.
    {"UnreachableGridPointOnly",
     "    workspace:\n      min: [-0.30, -0.30, -0.80]\n      max: [0.30, 0.30, -0.55]",
     "    workspace:\n      min: [-0.40, -0.40, -0.80]\n      max: [0.40, 0.40, -0.40]",
     "    workspace:\n      min: [-0.40, -0.40, -0.80]", "robots[1].workspace",
     ", -0.400) is not reachable"},
    {"BadPairName", "pairs: auto", "pairs: [[left, middle]]", "pairs:", "pairs[0][1]",
     "no robot named 'middle'"},
    {"PairWithItself", "pairs: auto", "pairs: [[left, left]]", "pairs:", "pairs[0]",
     "two different robots"},
    {"DuplicatePair", "pairs: auto", "pairs:\n  - [left, right]\n  - [right, left]",
     "[right, left]", "pairs[1]", "duplicate pair left-right"},
    {"PairsNotAuto", "pairs: auto", "pairs: all", "pairs:", "pairs", "must be auto"},
    {"BadLayout", "layout: 4d", "layout: 3d", "layout", "table.layout", "6d, 5d or 4d"},
    {"BadSymmetry", "symmetry: auto", "symmetry: on", "symmetry", "table.symmetry", "auto or off"},
    {"NegativeThreshold", "threshold: 0", "threshold: -1", "threshold", "table.threshold", ">= 0"},
    {"TooManyTools",
     "    tools:\n      - {center: [0, 0, -0.04], half_extents: [0.07, 0.07, 0.04]}\n",
     kNineTools.c_str(), "tools:", "robots[0].tools", "at most 8 tools"},
    {"ToolZeroExtent", "half_extents: [0.07, 0.07, 0.04]", "half_extents: [0.07, 0.07, 0]",
     "half_extents", "robots[0].tools[0].half_extents[2]", "must be > 0"},
    {"ToolMissingCenter", "{center: [0, 0, -0.04], half_extents", "{half_extents", "half_extents",
     "robots[0].tools[0].center", "missing required key"},
    {"BadSplitAxis", "  symmetry: auto\n", "  symmetry: auto\n  split: \"z,w\"\n", "split",
     "table.split", "unknown axis"},
    {"SplitCountFor5d", "layout: 4d", "layout: 5d\n  split: [z, \"z'\"]", "split", "table.split",
     "layout 5d splits 1"},
    {"SplitSameAxisTwice", "layout: 4d", "layout: 4d\n  split: [z, z]", "split", "table.split",
     "must differ"},
    {"SplitOn6d", "layout: 4d", "layout: 6d\n  split: \"z'\"", "split", "table.split",
     "layout 6d splits 0"},
    {"YawTwice", "yaw_deg: 90}", "yaw_deg: 90, yaw: 1.5}", "yaw: 1.5", "robots[1].mount.yaw",
     "not both"},
    // yaml-cpp notices the unclosed list where the next key starts.
    {"SyntaxError", "cells: [8, 8, 8]", "cells: [8, 8, 8", "table:", "(document)",
     "YAML syntax error"},
    {"TopLevelNotAMap", nullptr, "just words\n", "just", "(document)", "must be a mapping"},
    {"TopLevelList", nullptr, "- cell: c\n- robots: []\n", "- cell", "(document)",
     "must be a mapping"},
};

int LineOf(const std::string& text, const std::string& marker) {
  size_t pos = text.find(marker);
  if (pos == std::string::npos) return -1;
  // The marker's first character is on the line we want.
  int line = 1;
  for (size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  return line;
}

class BadConfigTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadConfigTest, NamesFileLineAndKeyPath) {
  const BadCase& c = GetParam();
  std::string text = kBase;
  if (c.find == nullptr) {
    text = c.replace;
  } else {
    size_t pos = text.find(c.find);
    ASSERT_NE(pos, std::string::npos) << "case does not apply: " << c.find;
    text.replace(pos, std::string(c.find).size(), c.replace);
  }
  int line = LineOf(text, c.line_of);
  ASSERT_GT(line, 0) << "marker not in the broken text: " << c.line_of;

  Result<CellConfig> r = ParseCellConfig(text, kSource);
  ASSERT_FALSE(r.ok()) << "accepted a bad config:\n" << text;
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  const std::string& m = r.status().message();
  const std::string prefix =
      std::string(kSource) + ":" + std::to_string(line) + ": " + c.path + ": ";
  EXPECT_EQ(m.substr(0, prefix.size()), prefix) << "message: " << m;
  EXPECT_NE(m.find(c.message), std::string::npos) << "message: " << m;
}

INSTANTIATE_TEST_SUITE_P(Cases, BadConfigTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BadCase>& i) { return i.param.name; });

TEST(BadConfigBaseTest, BaseIsValid) {
  // Every case above starts from kBase; it must itself load.
  Result<CellConfig> r = ParseCellConfig(kBase, kSource);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->robots.size(), 2u);
}

TEST(BadConfigBaseTest, GridPointCaseHasReachableCorners) {
  // UnreachableGridPointOnly above tests the grid-corner check only if the
  // box's own corners are all reachable; make sure they are.
  DeltaGeometry g{0.200, 0.350, 0.800, 0.060, 0.100, 0.012};
  for (int k = 0; k < 8; ++k) {
    std::array<double, 3> p{(k & 1) ? 0.40 : -0.40, (k & 2) ? 0.40 : -0.40,
                            (k & 4) ? -0.40 : -0.80};
    EXPECT_TRUE(DeltaReachable(g, p)) << k;
  }
  EXPECT_FALSE(DeltaReachable(g, {0, 0, -0.40}));
}

// All 27 grid corners of this workspace are reachable, but points right below
// an actuator axis near the top face (e.g. below arm 0's at x = base_radius -
// plate_radius = 0.14, y = 0) are too close to it: only the interior proof
// sees them.
TEST(BadConfigBaseTest, UnreachableInteriorPointOnly) {
  const char kText[] = R"(cell: hole
robots:
  - name: a
    kind: delta3
    geometry: &g {base_radius: 0.2, upper_arm: 0.35, lower_arm: 0.8, plate_radius: 0.06,
                  lower_arm_width: 0.1, rod_radius: 0.012}
    mount: {position: [0, 0, 0]}
    workspace: {min: [-0.4, -0.4, -0.8], max: [0.4, 0.4, -0.55]}
  - name: b
    kind: delta3
    geometry: *g
    mount: {position: [0.7, 0, 0]}
    workspace: {min: [-0.325, -0.30, -0.80], max: [0.275, 0.30, -0.435]}
grid: {cells: [2, 2, 2]}
)";
  const DeltaGeometry g{0.200, 0.350, 0.800, 0.060, 0.100, 0.012};
  const std::array<double, 3> lo{-0.325, -0.30, -0.80}, hi{0.275, 0.30, -0.435};
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 2; ++j)
      for (int k = 0; k <= 2; ++k) {
        std::array<double, 3> p{lo[0] + (hi[0] - lo[0]) * i / 2, lo[1] + (hi[1] - lo[1]) * j / 2,
                                lo[2] + (hi[2] - lo[2]) * k / 2};
        ASSERT_TRUE(DeltaReachable(g, p)) << i << j << k;  // the premise of this test
      }
  ASSERT_FALSE(DeltaReachable(g, {0.14, 0.0, -0.435}));
  Result<CellConfig> r = ParseCellConfig(kText, kSource);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind("bad.yaml:13: robots[1].workspace: interior point (", 0), 0u)
      << r.status().message();
  EXPECT_NE(r.status().message().find(") is not reachable (arm "), std::string::npos)
      << r.status().message();
}

TEST(BadConfigBaseTest, EmptyDocument) {
  for (const char* text : {"", "# only a comment\n"}) {
    Result<CellConfig> r = ParseCellConfig(text, kSource);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().message().rfind("bad.yaml:1: (document): ", 0), 0u)
        << r.status().message();
  }
}

TEST(BadConfigBaseTest, DeepNestingIsAnErrorNotACrash) {
  // yaml-cpp guards its recursion depth and throws; the loader reports it.
  const std::string deep = "cell: " + std::string(100000, '[') + std::string(100000, ']') + "\n";
  Result<CellConfig> r = ParseCellConfig(deep, kSource);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind("bad.yaml:1: (document): ", 0), 0u) << r.status().message();
}

TEST(BadConfigBaseTest, TwoDocuments) {
  std::string text = std::string(kBase) + "---\n" + kBase;
  Result<CellConfig> r = ParseCellConfig(text, kSource);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("more than one YAML document"), std::string::npos);
}

// yaml-cpp 0.7's LoadAll never returns on a stray ',' where a node should
// start (an empty document, again and again); the loader reports a syntax
// error on that line instead of hanging and filling memory.
TEST(BadConfigBaseTest, StrayCommaIsASyntaxError) {
  const std::string base_with_comma = "," + std::string(kBase).substr(1);
  for (const std::string& text : {std::string(",cell: two_delta\n"), std::string("# comment\n,\n"),
                                  std::string("[a, b]\n,c\n"), base_with_comma}) {
    Result<CellConfig> r = ParseCellConfig(text, kSource);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("YAML syntax error"), std::string::npos)
        << r.status().message();
  }
}

TEST(BadConfigBaseTest, MissingFileIsNotFound) {
  Result<CellConfig> r = LoadCellConfig("/nonexistent/dir/cell.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("/nonexistent/dir/cell.yaml"), std::string::npos);
}

}  // namespace
}  // namespace ctab
