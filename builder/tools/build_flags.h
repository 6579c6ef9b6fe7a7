// The options the build commands share, on CLI11 (common/cli): the
// table-layout overrides (--layout, --split, --threshold, --symmetry) of
// build, shard and merge, and --cells of build, merge and batch; what the
// commands do with them; the build time a table records.
#ifndef CTAB_BUILDER_TOOLS_BUILD_FLAGS_H_
#define CTAB_BUILDER_TOOLS_BUILD_FLAGS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/cli/cli.h"
#include "common/status.h"

namespace ctab {

// Flags given on the command line; unset ones leave the config's value.
struct TableFlags {
  std::optional<Layout> layout;
  std::optional<std::vector<int>> split;
  std::optional<uint32_t> threshold;
  std::optional<SymmetryMode> symmetry;
};

// --layout 6d|5d|4d, --split AXES, --threshold T (0..kMaxGridCells^2:
// cells of a 2D slice), --symmetry auto|off, into *flags; a bad value is a
// usage error naming the option.
void AddTableFlags(CLI::App& app, TableFlags* flags);

// --cells three|two: *three_valued is false after "two".
CLI::Option* AddCells(CLI::App& app, bool* three_valued);

// The config's table options with the flags applied, checked: the split
// axes must number 6 - dims for the layout (when a flag changes the layout
// but not the split, a config split of the wrong count falls back to the
// new layout's default).
Result<TableOptions> ApplyTableFlags(const TableOptions& config_table, const TableFlags& flags);

// Flags that reproduce `table` exactly (what a worker process is given).
std::vector<std::string> TableOptionsToArgs(const TableOptions& table);

// The build time recorded in a table: $SOURCE_DATE_EPOCH when set (the
// reproducible-builds convention, so that two builds can be compared byte
// for byte), else now. Errors: a malformed SOURCE_DATE_EPOCH.
Result<int64_t> BuildTimeUnix();

}  // namespace ctab

#endif  // CTAB_BUILDER_TOOLS_BUILD_FLAGS_H_
