// The config's tool limit must equal the model's fixed body capacity: a tool
// the model silently dropped would be a body never checked (a false
// negative). config cannot include the model, so this test ties the two.
#include <gtest/gtest.h>

#include <string>

#include "builder/config/cell_config.h"
#include "common/model/obb.h"

namespace ctab {
namespace {

static_assert(kMaxConfigTools == kMaxTools,
              "kMaxConfigTools (common/model/cell.h) must equal kMaxTools (common/model/obb.h)");
static_assert(3 + kMaxConfigTools <= kMaxBodies, "3 lower arms + every tool must fit a BodySet");

std::string CellWithTools(int n) {
  std::string tools = "    tools:\n";
  for (int i = 0; i < n; ++i)
    tools += "      - {center: [0, 0, " + std::to_string(-0.01 * i) +
             "], half_extents: [0.02, 0.02, 0.01]}\n";
  return "cell: tools\nrobots:\n"
         "  - name: a\n    kind: delta3\n"
         "    geometry: &g {base_radius: 0.2, upper_arm: 0.35, lower_arm: 0.8, plate_radius: "
         "0.06,\n"
         "                  lower_arm_width: 0.1, rod_radius: 0.012}\n" +
         tools +
         "    mount: {position: [0, 0, 0]}\n"
         "    workspace: &w {min: [-0.4, -0.4, -0.8], max: [0.4, 0.4, -0.55]}\n"
         "  - {name: b, kind: delta3, geometry: *g, mount: {position: [0.7, 0, 0]}, workspace: "
         "*w}\n"
         "grid: {cells: [2, 2, 2]}\n";
}

TEST(ToolLimitTest, AcceptsExactlyTheModelCapacity) {
  Result<CellConfig> at_limit = ParseCellConfig(CellWithTools(kMaxTools), "t.yaml");
  ASSERT_TRUE(at_limit.ok()) << at_limit.status().message();
  EXPECT_EQ(at_limit->robots[0].tools.size(), static_cast<size_t>(kMaxTools));
  Result<CellConfig> over = ParseCellConfig(CellWithTools(kMaxTools + 1), "t.yaml");
  ASSERT_FALSE(over.ok());
  EXPECT_NE(over.status().message().find("robots[0].tools: at most 8 tools"), std::string::npos)
      << over.status().message();
}

}  // namespace
}  // namespace ctab
