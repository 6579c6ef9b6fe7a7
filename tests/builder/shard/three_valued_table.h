// A three-valued table of a config, built, serialised and opened in the
// runtime: the set-up the tests that hold the runtime to the exact model
// share.
#ifndef CTAB_TESTS_BUILDER_SHARD_THREE_VALUED_TABLE_H_
#define CTAB_TESTS_BUILDER_SHARD_THREE_VALUED_TABLE_H_

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "common/format/table_writer.h"
#include "runtime/src/table.h"

namespace ctab::testing {

// Builds config with options, makes the table three-valued (content gets
// it) and opens its bytes (table). A failed step fails the test.
inline void OpenThreeValued(const CellConfig& config, const BuildOptions& options,
                            TableContent* content, std::unique_ptr<rt::Table>* table) {
  Result<TableContent> built = BuildTable(config, options);
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  *content = std::move(built).value();
  ASSERT_TRUE(MakeThreeValued(config, 2, content).ok());
  Result<std::string> bytes = SerializeTable(*content);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  std::string detail;
  ASSERT_EQ(rt::Table::OpenMemory(bytes->data(), bytes->size(), table, &detail), 0) << detail;
  ASSERT_TRUE((*table)->three_valued());
}

}  // namespace ctab::testing

#endif  // CTAB_TESTS_BUILDER_SHARD_THREE_VALUED_TABLE_H_
