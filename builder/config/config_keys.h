// The keys the cell config loader accepts, one table per mapping of the
// YAML (the top level, a robot, its geometry, tools, mount, workspace, the
// grid, the table options). The loader checks every mapping against its
// table, and AcceptedConfigKeys() lists the same tables, so the schema test
// compares schemas/cell.schema.json with exactly what the loader does.
#ifndef CTAB_BUILDER_CONFIG_CONFIG_KEYS_H_
#define CTAB_BUILDER_CONFIG_CONFIG_KEYS_H_

#include <cstddef>
#include <string>

namespace ctab {

struct KeyRule {
  const char* name;
  bool required;
};

struct KeyTable {
  const char* prefix;  // key path of the mapping, "" for the top level
  const KeyRule* rules;
  size_t count;
};

// The table of the mapping at key path `prefix` ("robots[].mount", "" for
// the top level); null if there is none.
const KeyTable* FindKeyTable(const std::string& prefix);

// The table's key closest to `name`, if it is a plausible typo (at most two
// edits, and fewer edits than half the name so "x" does not suggest "yaw");
// null otherwise.
const char* NearestKey(const std::string& name, const KeyTable& table);

}  // namespace ctab

#endif  // CTAB_BUILDER_CONFIG_CONFIG_KEYS_H_
