// The committed golden tables (tests/runtime/golden/*.ctab), and the table
// list of the tests that walk real tables: those named in an environment
// variable (comma-separated paths), else every golden table.
#ifndef CTAB_TESTS_RUNTIME_GOLDEN_TABLES_H_
#define CTAB_TESTS_RUNTIME_GOLDEN_TABLES_H_

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace ctab::testing {

// Every layout the writer produces, folded and multi-pair included, in
// both format versions.
inline const std::vector<std::string>& GoldenTableNames() {
  static const std::vector<std::string> names = {"v1_6d",    "v1_5d_folded", "v1_4d",
                                                 "v1_multi", "v2_6d",        "v2_5d_folded",
                                                 "v2_4d",    "v2_multi",     "v2_4d_mixed_kinds"};
  return names;
}

// The three-valued (version 3) golden tables, built by the builder's
// tests (tests/builder/shard/three_valued_golden_test.cc): the first four
// without CELL_BOUNDS (written before it), the rest with it. Apart from
// GoldenTableNames, whose users hold tables to the two-valued lookup.
inline const std::vector<std::string>& ThreeValuedGoldenTableNames() {
  static const std::vector<std::string> names = {
      "v3_two_delta_4d",        "v3_two_delta_booms_6d",        "v3_two_delta_booms_4d",
      "v3_three_delta_line_booms_4d", "v3_bounds_two_delta_4d", "v3_bounds_two_delta_booms_6d",
      "v3_bounds_two_delta_booms_4d", "v3_bounds_three_delta_line_booms_4d"};
  return names;
}

inline std::string GoldenTablePath(const std::string& name) {
  return std::string(CTAB_SOURCE_DIR) + "/tests/runtime/golden/" + name + ".ctab";
}

// The paths listed in $env_var, or every golden table if it is unset.
inline std::vector<std::string> TablesFromEnvOrGolden(const char* env_var) {
  std::vector<std::string> out;
  const char* env = std::getenv(env_var);
  if (env == nullptr) {
    for (const std::string& name : GoldenTableNames()) out.push_back(GoldenTablePath(name));
    return out;
  }
  std::stringstream ss(env);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace ctab::testing

#endif  // CTAB_TESTS_RUNTIME_GOLDEN_TABLES_H_
