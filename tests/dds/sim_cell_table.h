// Shared by the simulated-cell tests: a shipped cell's config and its table
// in a temporary file, built once per test suite by the sampler, and a
// backend that answers every query free (the cell without collision
// avoidance, the negative control).
#ifndef CTAB_TESTS_DDS_SIM_CELL_TABLE_H_
#define CTAB_TESTS_DDS_SIM_CELL_TABLE_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "builder/config/cell_config.h"
#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "common/format/table_writer.h"
#include "ctab/ctab.h"
#include "runtime/sim/query_backend.h"

namespace ctab::sim {

// Loads configs/<config_file> into *config and writes its table, at the
// config's own grid (three-valued if asked), to *path, a temporary file
// named after `tag` and the pid. Fails the calling test on any error.
inline void BuildSimCellTable(const std::string& config_file, bool three_valued,
                              const std::string& tag, CellConfig** config, std::string** path) {
  auto loaded = LoadCellConfig(std::string(CTAB_SOURCE_DIR) + "/configs/" + config_file);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  *config = new CellConfig(*loaded);
  BuildOptions o;
  o.table = (*config)->table;
  auto content = BuildTable(**config, o);
  ASSERT_TRUE(content.ok()) << content.status().ToString();
  if (three_valued) {
    ASSERT_TRUE(MakeThreeValued(**config, 2, &*content).ok());
  }
  auto bytes = SerializeTable(*content);
  ASSERT_TRUE(bytes.ok());
  *path = new std::string((std::filesystem::temp_directory_path() /
                           (tag + std::to_string(::getpid()) + ".ctab"))
                              .string());
  std::ofstream(**path, std::ios::binary) << *bytes;
}

// Removes what BuildSimCellTable made.
inline void RemoveSimCellTable(CellConfig** config, std::string** path) {
  if (*path != nullptr) std::filesystem::remove(**path);
  delete *path;
  delete *config;
  *path = nullptr;
  *config = nullptr;
}

// Answers every query "free".
class AlwaysFree : public QueryBackend {
 public:
  void Run(MotionQuery* q, int n) override {
    for (int i = 0; i < n; ++i) q[i].status = CTAB_FREE;
  }
  std::string Describe() const override { return "always free"; }
};

}  // namespace ctab::sim

#endif  // CTAB_TESTS_DDS_SIM_CELL_TABLE_H_
