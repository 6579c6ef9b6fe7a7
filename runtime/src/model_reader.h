// Decodes and verifies the MODEL and CELL_BOUNDS sections of a three-valued table
// (schemas/table_format.md, version 3) into the exact model's plain
// values. Every byte is treated as hostile: sizes are checked before each
// read, every value against docs/cell-model.md's rules (ModelError), and
// the config the model describes must hash to the table's config hash.
#ifndef CTAB_RUNTIME_SRC_MODEL_READER_H_
#define CTAB_RUNTIME_SRC_MODEL_READER_H_

#include <cstdint>
#include <string>

#include "runtime/src/table_view.h"

namespace ctab::rt {

// Parses `size` bytes at `data` for a table of view->robots.size() robots
// into view->model, then checks the model and that ConfigOfModel(...)
// hashes to view->config_hash. REQUIRES: META parsed (robots, grid, cell,
// config_hash, pairs). Returns 0 or CTAB_E_CORRUPT with *detail set.
int ParseModelSection(const uint8_t* data, uint64_t size, TableView* view, std::string* detail);

// Checks the CELL_BOUNDS section (`size` bytes at `data`, kept alive by the
// caller) and points view->cell_bounds into it: fixed part, robot count,
// cells per robot, origin and step finite with step > 0, and size exactly
// cells x bodies x 6 bytes per robot (bodies = 3 + tools of the model).
// The boxes themselves are the builder's claim, hashed with the rest of the
// content, as the cell sets are. REQUIRES: ParseModelSection succeeded.
// Returns 0 or CTAB_E_CORRUPT with *detail set.
int ParseCellBoundsSection(const uint8_t* data, uint64_t size, TableView* view,
                           std::string* detail);

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_MODEL_READER_H_
