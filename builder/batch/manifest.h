// The batch manifest: the cells of a line and the variants of each, every
// variant resolved into the cell config its table is built from.
//
//   line: packing_line              # optional name of the line
//   cells:
//     - cell: infeed                # optional: names the cell (default: the config's)
//       config: ../two_delta.yaml   # the base config, relative to the manifest
//       variants:                   # optional (default: one variant, "default")
//         - name: bare              # no overrides: the base as it is
//         - name: gripper           # overrides: tools per robot, grid, table
//           tools: {left: [...], right: [...]}
//           grid: {cells: [16, 16, 16]}
//           table: {layout: 5d}
//         - name: own
//           config: other.yaml      # or a plain config file of its own
//
// Validated like cell configs: unknown and duplicate keys, wrong types and
// out-of-range counts are errors reported as "<file>:<line>: <key path>:
// <what>"; a base config's own errors keep their file and line; an override
// that makes the config invalid is reported at the override's line with the
// config loader's message.
//
// Invariant: every ManifestTable's `config` is ParseCellConfig of its
// `resolved_yaml`, so building that text with `ctab-build build` gives the
// batch's table byte for byte. A plain config's text is the file's own.
#ifndef CTAB_BUILDER_BATCH_MANIFEST_H_
#define CTAB_BUILDER_BATCH_MANIFEST_H_

#include <cstddef>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/status.h"

namespace ctab {

// Bounds on a manifest: far beyond a real line, small enough that a bad
// file cannot make the batch load thousands of configs.
inline constexpr size_t kMaxManifestBytes = size_t{1} << 20;
inline constexpr size_t kMaxManifestCells = 256;
inline constexpr size_t kMaxVariantsPerCell = 64;
inline constexpr size_t kMaxManifestTables = 1024;

struct ManifestTable {
  std::string cell;           // the table's cell name (config.cell)
  std::string variant;        // unique within the cell
  std::string where;          // "<manifest>:<line>" of the variant, for messages
  std::string config_source;  // the base or plain config file
  bool plain = false;         // the config file as it is (no override, no rename)
  std::string resolved_yaml;  // the config text the table is built from
  CellConfig config;          // ParseCellConfig(resolved_yaml)
};

struct Manifest {
  std::string path;
  std::string line;                   // empty when not given
  std::vector<ManifestTable> tables;  // in manifest order
};

// Reads and validates a manifest; config paths are relative to its folder
// (absolute ones as they are). Never throws.
Result<Manifest> LoadManifest(const std::string& path);
// The same from text; `source` names it in messages, `base_dir` anchors
// relative config paths ("" = the current directory).
Result<Manifest> ParseManifest(const std::string& text, const std::string& source,
                               const std::string& base_dir);

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_MANIFEST_H_
