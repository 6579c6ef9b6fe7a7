// The cell a table is built for, as plain values: robots (Delta3 geometry,
// tools, mount, workspace), the grid and the pairs (docs/cell-model.md,
// Section 1). The config loader (builder/config) fills it from YAML; the
// exact model, the builder and the tools read it. Standard library only.
// All lengths in metres, angles in radians.
#ifndef CTAB_COMMON_MODEL_CELL_H_
#define CTAB_COMMON_MODEL_CELL_H_

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/format/table_content.h"

namespace ctab {

struct DeltaGeometry {
  double base_radius = 0;      // base centre to each actuator axis
  double upper_arm = 0;        // actuator axis to elbow ball joint
  double lower_arm = 0;        // elbow ball joint to plate ball joint
  double plate_radius = 0;     // plate centre (TCP) to each plate ball joint
  double lower_arm_width = 0;  // distance between the two parallel rods
  double rod_radius = 0;       // radius of each rod
};

// A box fixed to the plate: centre relative to the TCP, axes of the base frame.
struct ToolBox {
  std::array<double, 3> center{};
  std::array<double, 3> half_extents{};
};

struct Mount {
  std::array<double, 3> position{};  // base frame origin in the world frame
  double yaw = 0;                    // radians about world z
};

struct WorkspaceBox {
  std::array<double, 3> min{};  // TCP box in the base frame
  std::array<double, 3> max{};
};

struct RobotConfig {
  std::string name;
  std::string kind;  // "delta3"
  DeltaGeometry geometry;
  std::vector<ToolBox> tools;
  Mount mount;
  WorkspaceBox workspace;
};

enum class SymmetryMode { kAuto, kOff };

// The optional `table:` section; command-line flags override it.
struct TableOptions {
  Layout layout = Layout::k4D;
  uint32_t threshold = 0;
  SymmetryMode symmetry = SymmetryMode::kAuto;
  // Split axes in the pair's 6D numbering (0..5, see common/format/table_content.h);
  // empty = the layout's default (5D: {5}, 4D: {2, 5}).
  std::vector<int> split;
};

// Most tool boxes per robot. Must equal kMaxTools of common/model/obb.h
// (the model's fixed-capacity BodySet); config does not depend on the model,
// so the model side checks static_assert(kMaxConfigTools == kMaxTools).
inline constexpr int kMaxConfigTools = 8;

// Grid counts per axis: powers of two in [kMinGridCells, kMaxGridCells]
// (Morton codes of a pair's 6D key use 10 bits per axis).
inline constexpr uint32_t kMinGridCells = 2;
inline constexpr uint32_t kMaxGridCells = 1024;

struct CellConfig {
  std::string source;  // file the config came from (for messages)
  std::string cell;
  std::vector<RobotConfig> robots;
  std::array<uint32_t, 3> grid{};  // cells per robot axis x, y, z
  TableOptions table;
  bool pairs_auto = true;
  // When !pairs_auto: robot indices, first < second, sorted, no duplicates
  // (a set of pairs; the order they were written in carries no meaning).
  std::vector<std::pair<int, int>> pairs;
};

// A hash of the config's meaning (not its text): two files that parse to the
// same values hash the same. Covers everything that changes the table
// (robots, geometry, tools, mounts, workspaces, grid, pairs) but not the
// `table:` options, which are recorded in the table separately.
uint64_t ConfigHash(const CellConfig& config);

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_CELL_H_
