// The exact model as a table carries it (TableContent::model, the MODEL
// section of schemas/table_format.md) and as the exact checker wants it
// (CellConfig). The builder turns the config into the model; the runtime
// turns the model, the names, workspaces, grid and pairs of a verified
// table back into the config and checks that it hashes to the table's
// config hash, so the model a runtime evaluates is the one the table was
// built from. Standard library and Eigen only (compiled into libctab).
#ifndef CTAB_COMMON_MODEL_TABLE_MODEL_H_
#define CTAB_COMMON_MODEL_TABLE_MODEL_H_

#include <string>
#include <vector>

#include "common/format/table_content.h"
#include "common/model/cell.h"
#include "common/model/exact_check.h"

namespace ctab {

// The model part of `config`.
CellModel ModelOfConfig(const CellConfig& config);

// The config a table describes: cell name, robots (names, workspaces from
// `robots`, geometry, tools and mount from `model`), grid, pairs mode and
// listed pairs. REQUIRES: model.robots.size() == robots.size().
CellConfig ConfigOfModel(const std::string& cell, const std::vector<RobotInfo>& robots,
                         const std::array<uint32_t, 3>& grid, const CellModel& model);

// Empty if `model` is a valid Delta3 model for `robot_count` robots
// (docs/cell-model.md Section 1.2's rules on every value: finite, > 0,
// lower_arm > upper_arm, rod_radius < lower_arm_width / 2, at most 8 tools
// with half extents > 0, finite mounts; listed pairs in range, a < b,
// sorted, distinct, and present iff !pairs_auto); else what is wrong.
std::string ModelError(const CellModel& model, size_t robot_count);

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_TABLE_MODEL_H_
