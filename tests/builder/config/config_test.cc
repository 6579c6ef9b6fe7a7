// The shipped configs load with the values they document; anchors, yaw
// conversion, ConfigHash, layout and split-axis names.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "builder/config/cell_config.h"

namespace ctab {
namespace {

const std::string kConfigs = std::string(CTAB_SOURCE_DIR) + "/configs/";

void ExpectDefaultGeometry(const DeltaGeometry& g) {
  EXPECT_EQ(g.base_radius, 0.200);
  EXPECT_EQ(g.upper_arm, 0.350);
  EXPECT_EQ(g.lower_arm, 0.800);
  EXPECT_EQ(g.plate_radius, 0.060);
  EXPECT_EQ(g.lower_arm_width, 0.100);
  EXPECT_EQ(g.rod_radius, 0.012);
}

void ExpectDefaultWorkspace(const WorkspaceBox& w) {
  EXPECT_EQ(w.min, (std::array<double, 3>{-0.40, -0.40, -0.80}));
  EXPECT_EQ(w.max, (std::array<double, 3>{0.40, 0.40, -0.55}));
}

TEST(ShippedConfigTest, TwoDelta) {
  Result<CellConfig> r = LoadCellConfig(kConfigs + "two_delta.yaml");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const CellConfig& c = *r;
  EXPECT_EQ(c.source, kConfigs + "two_delta.yaml");
  EXPECT_EQ(c.cell, "two_delta");
  ASSERT_EQ(c.robots.size(), 2u);
  EXPECT_EQ(c.robots[0].name, "left");
  EXPECT_EQ(c.robots[1].name, "right");
  for (const RobotConfig& robot : c.robots) {
    SCOPED_TRACE(robot.name);
    EXPECT_EQ(robot.kind, "delta3");
    ExpectDefaultGeometry(robot.geometry);  // robots[1] gets it through the alias *delta
    ExpectDefaultWorkspace(robot.workspace);
    EXPECT_TRUE(robot.tools.empty());
    EXPECT_EQ(robot.mount.yaw, 0.0);
  }
  EXPECT_EQ(c.robots[0].mount.position, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(c.robots[1].mount.position, (std::array<double, 3>{0.70, 0, 0}));
  EXPECT_EQ(c.grid, (std::array<uint32_t, 3>{16, 16, 16}));
  EXPECT_EQ(c.table.layout, Layout::k4D);
  EXPECT_EQ(c.table.threshold, 0u);
  EXPECT_EQ(c.table.symmetry, SymmetryMode::kAuto);
  EXPECT_TRUE(c.table.split.empty());
  EXPECT_TRUE(c.pairs_auto);
  EXPECT_TRUE(c.pairs.empty());
}

TEST(ShippedConfigTest, TwoDeltaFineIsTwoDeltaAt32) {
  Result<CellConfig> fine = LoadCellConfig(kConfigs + "two_delta_fine.yaml");
  Result<CellConfig> coarse = LoadCellConfig(kConfigs + "two_delta.yaml");
  ASSERT_TRUE(fine.ok()) << fine.status().message();
  ASSERT_TRUE(coarse.ok()) << coarse.status().message();
  EXPECT_EQ(fine->grid, (std::array<uint32_t, 3>{32, 32, 32}));
  ASSERT_EQ(fine->robots.size(), 2u);
  for (const RobotConfig& robot : fine->robots) {
    ExpectDefaultGeometry(robot.geometry);
    ExpectDefaultWorkspace(robot.workspace);
  }
  // Same cell apart from its name and grid: setting those equal gives the same hash.
  CellConfig f = *fine;
  f.cell = coarse->cell;
  f.grid = coarse->grid;
  EXPECT_EQ(ConfigHash(f), ConfigHash(*coarse));
  EXPECT_NE(ConfigHash(*fine), ConfigHash(*coarse));
}

TEST(ShippedConfigTest, ThreeDeltaLine) {
  Result<CellConfig> r = LoadCellConfig(kConfigs + "three_delta_line.yaml");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const CellConfig& c = *r;
  ASSERT_EQ(c.robots.size(), 3u);
  const double xs[] = {0.0, 0.70, 1.40};
  for (size_t i = 0; i < 3; ++i) {
    const RobotConfig& robot = c.robots[i];
    SCOPED_TRACE(robot.name);
    ExpectDefaultGeometry(robot.geometry);
    ExpectDefaultWorkspace(robot.workspace);  // alias *ws
    EXPECT_EQ(robot.mount.position, (std::array<double, 3>{xs[i], 0, 0}));
    ASSERT_EQ(robot.tools.size(), 1u);  // alias *gripper
    EXPECT_EQ(robot.tools[0].center, (std::array<double, 3>{0, 0, -0.04}));
    EXPECT_EQ(robot.tools[0].half_extents, (std::array<double, 3>{0.07, 0.07, 0.04}));
  }
  EXPECT_EQ(c.grid, (std::array<uint32_t, 3>{16, 16, 16}));
  EXPECT_TRUE(c.pairs_auto);
}

// A small valid cell the tests below vary.
std::string Cell(const std::string& mount1, const std::string& extra = "") {
  return R"(cell: c
robots:
  - name: a
    kind: delta3
    geometry: &g {base_radius: 0.2, upper_arm: 0.35, lower_arm: 0.8, plate_radius: 0.06,
                  lower_arm_width: 0.1, rod_radius: 0.012}
    mount: {position: [0, 0, 0]}
    workspace: &w {min: [-0.4, -0.4, -0.8], max: [0.4, 0.4, -0.55]}
  - name: b
    kind: delta3
    geometry: *g
    mount: )" +
         mount1 + R"(
    workspace: *w
grid: {cells: [4, 8, 2]}
)" + extra;
}

TEST(CellConfigTest, YawConversionAndDefault) {
  struct Case {
    const char* mount;
    double yaw;
  };
  const double kPi = std::acos(-1.0);
  const Case cases[] = {{"{position: [1, 0, 0], yaw_deg: 90}", kPi / 2},
                        {"{position: [1, 0, 0], yaw_deg: -180}", -kPi},
                        {"{position: [1, 0, 0], yaw_deg: 30.5}", 30.5 * kPi / 180},
                        {"{position: [1, 0, 0], yaw: 1.25}", 1.25},
                        {"{position: [1, 0, 0]}", 0.0}};
  for (const Case& c : cases) {
    Result<CellConfig> r = ParseCellConfig(Cell(c.mount), "yaw.yaml");
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_NEAR(r->robots[1].mount.yaw, c.yaw, 1e-15) << c.mount;
    EXPECT_EQ(r->robots[0].mount.yaw, 0.0);  // no yaw key: 0
  }
}

TEST(CellConfigTest, NonCubicGridAndDefaults) {
  Result<CellConfig> r = ParseCellConfig(Cell("{position: [1, 0, 0]}"), "g.yaml");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->grid, (std::array<uint32_t, 3>{4, 8, 2}));
  // No table: section: the defaults of cell_config.h.
  EXPECT_EQ(r->table.layout, Layout::k4D);
  EXPECT_EQ(r->table.threshold, 0u);
  EXPECT_EQ(r->table.symmetry, SymmetryMode::kAuto);
  EXPECT_TRUE(r->pairs_auto);
}

TEST(CellConfigTest, TableSection) {
  struct Case {
    const char* table;
    Layout layout;
    uint32_t threshold;
    SymmetryMode symmetry;
    std::vector<int> split;
  };
  const Case cases[] = {
      {"table: {layout: 6d}", Layout::k6D, 0, SymmetryMode::kAuto, {}},
      {"table: {layout: 5d, split: \"z'\"}", Layout::k5D, 0, SymmetryMode::kAuto, {5}},
      {"table: {layout: 5d, split: [y]}", Layout::k5D, 0, SymmetryMode::kAuto, {1}},
      {"table: {layout: 4d, threshold: 7, symmetry: off, split: \"y,y'\"}",
       Layout::k4D,
       7,
       SymmetryMode::kOff,
       {1, 4}},
      {"table: {split: [z, \"z'\"]}", Layout::k4D, 0, SymmetryMode::kAuto, {2, 5}},
      {"table: {split: \"zz'\", threshold: +3}", Layout::k4D, 3, SymmetryMode::kAuto, {2, 5}},
  };
  for (const Case& c : cases) {
    Result<CellConfig> r = ParseCellConfig(Cell("{position: [1, 0, 0]}", c.table), "t.yaml");
    ASSERT_TRUE(r.ok()) << c.table << ": " << r.status().message();
    EXPECT_EQ(r->table.layout, c.layout) << c.table;
    EXPECT_EQ(r->table.threshold, c.threshold) << c.table;
    EXPECT_EQ(r->table.symmetry, c.symmetry) << c.table;
    EXPECT_EQ(r->table.split, c.split) << c.table;
  }
}

TEST(CellConfigTest, ExplicitPairsAreSortedIndexPairs) {
  std::string text = R"(cell: three
robots:
  - {name: p, kind: delta3, geometry: &g {base_radius: 0.2, upper_arm: 0.35, lower_arm: 0.8,
     plate_radius: 0.06, lower_arm_width: 0.1, rod_radius: 0.012},
     mount: {position: [0, 0, 0]}, workspace: &w {min: [-0.4, -0.4, -0.8], max: [0.4, 0.4, -0.55]}}
  - {name: q, kind: delta3, geometry: *g, mount: {position: [0.7, 0, 0]}, workspace: *w}
  - {name: r, kind: delta3, geometry: *g, mount: {position: [1.4, 0, 0]}, workspace: *w}
grid: {cells: [2, 2, 2]}
pairs: [[r, q], [q, p]]
)";
  Result<CellConfig> r = ParseCellConfig(text, "p.yaml");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->pairs_auto);
  EXPECT_EQ(r->pairs, (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
}

TEST(ConfigHashTest, MeaningNotText) {
  // Same values, different spelling: block vs flow, yaw_deg 0 vs yaw 0 vs
  // none, -0 vs 0, comments, table options.
  std::string a = Cell("{position: [1, 0, 0], yaw_deg: 0}");
  std::string b = Cell("{position: [1.0, -0, 0.0], yaw: 0}  # a comment",
                       "table: {layout: 6d, threshold: 9}\npairs: auto\n");
  std::string c = Cell("\n      position: [1e0, 0, 0]");
  Result<CellConfig> ra = ParseCellConfig(a, "a.yaml");
  Result<CellConfig> rb = ParseCellConfig(b, "b.yaml");
  Result<CellConfig> rc = ParseCellConfig(c, "c.yaml");
  ASSERT_TRUE(ra.ok()) << ra.status().message();
  ASSERT_TRUE(rb.ok()) << rb.status().message();
  ASSERT_TRUE(rc.ok()) << rc.status().message();
  EXPECT_EQ(ConfigHash(*ra), ConfigHash(*rb));
  EXPECT_EQ(ConfigHash(*ra), ConfigHash(*rc));
}

TEST(ConfigHashTest, EveryMeaningfulFieldChangesIt) {
  Result<CellConfig> base = LoadCellConfig(kConfigs + "three_delta_line.yaml");
  ASSERT_TRUE(base.ok()) << base.status().message();
  const uint64_t h0 = ConfigHash(*base);
  struct Change {
    const char* name;
    void (*apply)(CellConfig&);
  };
  const Change changes[] = {
      {"cell", [](CellConfig& c) { c.cell = "other"; }},
      {"name", [](CellConfig& c) { c.robots[1].name = "bb"; }},
      {"kind", [](CellConfig& c) { c.robots[1].kind = "delta4"; }},
      {"base_radius", [](CellConfig& c) { c.robots[0].geometry.base_radius += 1e-12; }},
      {"upper_arm", [](CellConfig& c) { c.robots[0].geometry.upper_arm += 1e-12; }},
      {"lower_arm", [](CellConfig& c) { c.robots[2].geometry.lower_arm += 1e-12; }},
      {"plate_radius", [](CellConfig& c) { c.robots[0].geometry.plate_radius += 1e-12; }},
      {"width", [](CellConfig& c) { c.robots[0].geometry.lower_arm_width += 1e-12; }},
      {"rod", [](CellConfig& c) { c.robots[0].geometry.rod_radius += 1e-12; }},
      {"tool_center", [](CellConfig& c) { c.robots[1].tools[0].center[2] = -0.05; }},
      {"tool_half", [](CellConfig& c) { c.robots[1].tools[0].half_extents[0] = 0.08; }},
      {"tool_count", [](CellConfig& c) { c.robots[1].tools.push_back(c.robots[1].tools[0]); }},
      {"position", [](CellConfig& c) { c.robots[1].mount.position[1] = 0.01; }},
      {"yaw", [](CellConfig& c) { c.robots[1].mount.yaw = 0.1; }},
      {"ws_min", [](CellConfig& c) { c.robots[2].workspace.min[0] = -0.3; }},
      {"ws_max", [](CellConfig& c) { c.robots[2].workspace.max[2] = -0.6; }},
      {"grid", [](CellConfig& c) { c.grid[2] = 8; }},
      {"robot_order", [](CellConfig& c) { std::swap(c.robots[0], c.robots[1]); }},
      {"pairs",
       [](CellConfig& c) {
         c.pairs_auto = false;
         c.pairs = {{0, 1}};
       }},
  };
  for (const Change& ch : changes) {
    CellConfig c = *base;
    ch.apply(c);
    EXPECT_NE(ConfigHash(c), h0) << ch.name;
  }
  // Not covered on purpose: table options and the source file name.
  CellConfig c = *base;
  c.source = "elsewhere.yaml";
  c.table.layout = Layout::k6D;
  c.table.threshold = 5;
  c.table.symmetry = SymmetryMode::kOff;
  c.table.split = {1};
  EXPECT_EQ(ConfigHash(c), h0);
}

TEST(LayoutNamesTest, ParseLayout) {
  EXPECT_EQ(*ParseLayout("6d"), Layout::k6D);
  EXPECT_EQ(*ParseLayout("5d"), Layout::k5D);
  EXPECT_EQ(*ParseLayout("4d"), Layout::k4D);
  for (const char* bad : {"", "3d", "4", "4D ", "d4", "6dd"})
    EXPECT_FALSE(ParseLayout(bad).ok()) << bad;
}

TEST(LayoutNamesTest, ParseSplitAxes) {
  struct Case {
    const char* text;
    std::vector<int> axes;
    const char* canonical;
  };
  const Case cases[] = {{"z,z'", {2, 5}, "zz'"},  {"zz'", {2, 5}, "zz'"},
                        {"y,y'", {1, 4}, "yy'"},  {"z'", {5}, "z'"},
                        {"y'", {4}, "y'"},        {"x", {0}, "x"},
                        {"x', y", {3, 1}, "x'y"}, {" z ,  x' ", {2, 3}, "zx'"}};
  for (const Case& c : cases) {
    Result<std::vector<int>> r = ParseSplitAxes(c.text);
    ASSERT_TRUE(r.ok()) << c.text << ": " << r.status().message();
    EXPECT_EQ(*r, c.axes) << c.text;
    EXPECT_EQ(SplitAxesName(*r), c.canonical);
    // The name parses back to the same axes.
    EXPECT_EQ(*ParseSplitAxes(SplitAxesName(*r)), c.axes);
  }
  for (const char* bad : {"", ",", "w", "z''", "'z", "z,z", "x,y,z", "Z", "z;z'", "zz"})
    EXPECT_FALSE(ParseSplitAxes(bad).ok()) << bad;
}

TEST(AcceptedConfigKeysTest, ListsEveryMappingKey) {
  std::vector<std::string> keys = AcceptedConfigKeys();
  std::set<std::string> unique(keys.begin(), keys.end());
  EXPECT_EQ(unique.size(), keys.size());
  for (const char* k : {"cell", "robots", "grid", "grid.cells", "table.split", "pairs",
                        "robots[].geometry.upper_arm", "robots[].tools[].half_extents",
                        "robots[].mount.yaw_deg", "robots[].mount.yaw", "robots[].workspace.min"})
    EXPECT_EQ(unique.count(k), 1u) << k;
}

}  // namespace
}  // namespace ctab
