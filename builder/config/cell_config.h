// The cell config of spec Section 1, parsed and validated.
//
// LoadCellConfig() reads a YAML file, rejects unknown keys, checks every rule
// of the spec and reports the first problem as
//   "<file>:<line>: <key path>: <what is wrong>"
// e.g. "configs/x.yaml:12: robots[1].geometry.upper_arm: must be > 0".
// All lengths in metres, angles in radians (yaw_deg is converted on load).
#ifndef CTAB_BUILDER_CONFIG_CELL_CONFIG_H_
#define CTAB_BUILDER_CONFIG_CELL_CONFIG_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "common/table_content.h"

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
  // Split axes in the pair's 6D numbering (0..5, see common/table_content.h);
  // empty = the layout's default (5D: {5}, 4D: {2, 5}).
  std::vector<int> split;
};

// Most tool boxes per robot. Must equal kMaxTools of builder/model/obb.h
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

// Reads, parses and validates a config file, including reachability: every
// workspace corner, every grid-cell corner (the first unreachable one is
// reported), then every point in between, proved by interval bisection
// (builder/config/reachability.h); a workspace that grazes the reach limit
// within ~1 um cannot be proved and is rejected too.
// Never throws; every failure is a Status (kNotFound/kIoError for the file,
// kInvalidArgument for its content). Thread-safe (no shared state).
Result<CellConfig> LoadCellConfig(const std::string& path);
// The same from text; `source` names it in messages.
Result<CellConfig> ParseCellConfig(const std::string& yaml_text, const std::string& source);

// Every key path the loader accepts, in the form "robots[].geometry.upper_arm"
// ("[]" marks a list element). Built from the same tables the loader checks
// keys against; schemas/cell.schema.json must document exactly these.
std::vector<std::string> AcceptedConfigKeys();

// A hash of the config's meaning (not its text): two files that parse to the
// same values hash the same. Covers everything that changes the table
// (robots, geometry, tools, mounts, workspaces, grid, pairs) but not the
// `table:` options, which are recorded in the table separately.
uint64_t ConfigHash(const CellConfig& config);

// Parses "6d" | "5d" | "4d"; "x,y'" style split lists ("z,z'", "y,y'", "z'").
Result<Layout> ParseLayout(const std::string& text);
Result<std::vector<int>> ParseSplitAxes(const std::string& text);
std::string SplitAxesName(const std::vector<int>& axes);  // "zz'", "yy'", "z'"

}  // namespace ctab

#endif  // CTAB_BUILDER_CONFIG_CELL_CONFIG_H_
