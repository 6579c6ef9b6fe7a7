// Shared helpers for the model tests: the shipped configs.
#ifndef CTAB_TESTS_COMMON_MODEL_MODEL_TEST_UTIL_H_
#define CTAB_TESTS_COMMON_MODEL_MODEL_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "builder/config/cell_config.h"

namespace ctab::testing {

inline const std::vector<std::string>& ShippedConfigNames() {
  static const std::vector<std::string> names = {"two_delta", "two_delta_fine", "three_delta_line"};
  return names;
}

inline std::string ConfigPath(const std::string& name) {
  return std::string(CTAB_SOURCE_DIR) + "/configs/" + name + ".yaml";
}

// Loads configs/<name>.yaml; fails the test (fatally) if it does not load.
inline CellConfig LoadShipped(const std::string& name) {
  Result<CellConfig> config = LoadCellConfig(ConfigPath(name));
  if (!config.ok()) {
    ADD_FAILURE() << name << ": " << config.status().ToString();
    return CellConfig{};
  }
  return *config;
}

}  // namespace ctab::testing

#endif  // CTAB_TESTS_COMMON_MODEL_MODEL_TEST_UTIL_H_
