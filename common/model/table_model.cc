#include "common/model/table_model.h"

#include <cmath>

namespace ctab {

CellModel ModelOfConfig(const CellConfig& config) {
  CellModel m;
  for (const RobotConfig& r : config.robots) {
    ModelRobot mr;
    const DeltaGeometry& g = r.geometry;
    mr.base_radius = g.base_radius;
    mr.upper_arm = g.upper_arm;
    mr.lower_arm = g.lower_arm;
    mr.plate_radius = g.plate_radius;
    mr.lower_arm_width = g.lower_arm_width;
    mr.rod_radius = g.rod_radius;
    for (const ToolBox& t : r.tools) mr.tools.push_back({t.center, t.half_extents});
    mr.position = r.mount.position;
    mr.yaw = r.mount.yaw;
    m.robots.push_back(std::move(mr));
  }
  m.pairs_auto = config.pairs_auto;
  if (!config.pairs_auto) {
    for (const auto& [a, b] : config.pairs) {
      m.listed_pairs.push_back({static_cast<uint32_t>(a), static_cast<uint32_t>(b)});
    }
  }
  return m;
}

CellConfig ConfigOfModel(const std::string& cell, const std::vector<RobotInfo>& robots,
                         const std::array<uint32_t, 3>& grid, const CellModel& model) {
  CellConfig c;
  c.cell = cell;
  c.grid = grid;
  for (size_t i = 0; i < robots.size() && i < model.robots.size(); ++i) {
    const ModelRobot& mr = model.robots[i];
    RobotConfig r;
    r.name = robots[i].name;
    r.kind = "delta3";
    r.geometry = {mr.base_radius,  mr.upper_arm,       mr.lower_arm,
                  mr.plate_radius, mr.lower_arm_width, mr.rod_radius};
    for (const ModelTool& t : mr.tools) r.tools.push_back({t.center, t.half_extents});
    r.mount.position = mr.position;
    r.mount.yaw = mr.yaw;
    r.workspace.min = robots[i].workspace_min;
    r.workspace.max = robots[i].workspace_max;
    c.robots.push_back(std::move(r));
  }
  c.pairs_auto = model.pairs_auto;
  for (const auto& p : model.listed_pairs) {
    c.pairs.emplace_back(static_cast<int>(p[0]), static_cast<int>(p[1]));
  }
  return c;
}

std::string ModelError(const CellModel& model, size_t robot_count) {
  if (model.robots.size() != robot_count) return "robot count differs from META";
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  for (size_t i = 0; i < model.robots.size(); ++i) {
    const ModelRobot& r = model.robots[i];
    const std::string where = "robot " + std::to_string(i) + ": ";
    for (double v : {r.base_radius, r.upper_arm, r.lower_arm, r.plate_radius, r.lower_arm_width,
                     r.rod_radius}) {
      if (!positive(v)) return where + "geometry value not finite and > 0";
    }
    if (!(r.lower_arm > r.upper_arm)) return where + "lower_arm must exceed upper_arm";
    if (!(r.rod_radius < r.lower_arm_width / 2)) return where + "rod_radius >= lower_arm_width / 2";
    if (r.tools.size() > static_cast<size_t>(kMaxConfigTools)) return where + "more than 8 tools";
    for (const ModelTool& t : r.tools) {
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(t.center[k]) || !positive(t.half_extents[k])) {
          return where + "tool box not finite or with a half extent <= 0";
        }
      }
    }
    for (double v : r.position) {
      if (!std::isfinite(v)) return where + "mount position not finite";
    }
    if (!std::isfinite(r.yaw)) return where + "mount yaw not finite";
  }
  if (model.pairs_auto != model.listed_pairs.empty()) {
    return "listed pairs must be given exactly when pairs are not auto";
  }
  for (size_t k = 0; k < model.listed_pairs.size(); ++k) {
    const auto& p = model.listed_pairs[k];
    if (!(p[0] < p[1] && p[1] < robot_count)) return "listed pair out of range or unordered";
    if (k > 0 && !(model.listed_pairs[k - 1] < p)) return "listed pairs not sorted and distinct";
  }
  return "";
}

}  // namespace ctab
