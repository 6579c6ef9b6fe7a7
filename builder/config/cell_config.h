// The cell config of docs/cell-model.md Section 1, parsed and validated.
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
#include "common/model/cell.h"

namespace ctab {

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

// Parses "6d" | "5d" | "4d"; "x,y'" style split lists ("z,z'", "y,y'", "z'").
Result<Layout> ParseLayout(const std::string& text);
Result<std::vector<int>> ParseSplitAxes(const std::string& text);
std::string SplitAxesName(const std::vector<int>& axes);  // "zz'", "yy'", "z'"

}  // namespace ctab

#endif  // CTAB_BUILDER_CONFIG_CELL_CONFIG_H_
