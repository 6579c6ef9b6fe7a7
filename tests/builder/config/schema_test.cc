// schemas/cell.schema.json agrees with the loader: (a) every shipped config
// conforms to it, (b) the keys it documents are exactly the keys the loader
// accepts, and (c) the keys it marks required are exactly the ones whose
// removal the loader reports as missing.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "tests/builder/config/json_reader.h"
#include "tests/builder/config/yaml_schema_check.h"

namespace ctab {
namespace {

using ::ctab::testing::Json;
using ::ctab::testing::ParseJson;
using ::ctab::testing::YamlSchemaCheck;

const std::string kSource = CTAB_SOURCE_DIR;
const char* const kShipped[] = {"two_delta.yaml", "two_delta_fine.yaml", "three_delta_line.yaml",
                                "four_delta_conveyor.yaml"};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class SchemaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    const std::string text = ReadFile(kSource + "/schemas/cell.schema.json");
    ASSERT_FALSE(text.empty());
    ASSERT_TRUE(ParseJson(text, &schema_, &error)) << error;
  }
  Json schema_;
};

TEST_F(SchemaTest, IsDraft202012AndClosed) {
  const Json* s = schema_.Find("$schema");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->string, "https://json-schema.org/draft/2020-12/schema");
  const Json* extra = schema_.Find("additionalProperties");
  ASSERT_NE(extra, nullptr);
  EXPECT_TRUE(extra->is(Json::Type::kBool) && !extra->boolean);
  // Every keyword the schema uses is one the checker below implements.
  YamlSchemaCheck check(schema_);
  EXPECT_TRUE(check.UnsupportedKeywords().empty())
      << "unsupported: " << *check.UnsupportedKeywords().begin();
}

TEST_F(SchemaTest, ShippedConfigsConform) {
  YamlSchemaCheck check(schema_);
  for (const char* file : kShipped) {
    YAML::Node doc = YAML::LoadFile(kSource + "/configs/" + file);
    std::vector<std::string> errors;
    EXPECT_TRUE(check.Check(doc, &errors)) << file << ": " << errors.front();
    // And the loader takes them.
    Result<CellConfig> r = LoadCellConfig(kSource + "/configs/" + file);
    EXPECT_TRUE(r.ok()) << r.status().message();
  }
}

// The checker is only worth something if it rejects what the schema forbids.
TEST_F(SchemaTest, CheckerRejectsViolations) {
  struct Case {
    const char* name;
    const char* find;
    const char* replace;
    const char* error_path;  // expected prefix of some error
  };
  const Case cases[] = {
      {"unknown_key", "pairs: auto", "pairs: auto\ncolour: red", "(document): key 'colour'"},
      {"missing_required",
       "      rod_radius: 0.012         # radius of each rod; must be < lower_arm_width / 2\n", "",
       "robots[0].geometry: missing required 'rod_radius'"},
      {"bad_kind", "kind: delta3", "kind: scara", "robots[0].kind"},
      {"grid_not_pow2", "cells: [16, 16, 16]", "cells: [16, 12, 16]", "grid.cells[1]"},
      {"grid_two", "cells: [16, 16, 16]", "cells: [16, 16]", "grid.cells"},
      {"negative_length", "upper_arm: 0.350", "upper_arm: -0.350", "robots[0].geometry.upper_arm"},
      {"string_for_number", "upper_arm: 0.350", "upper_arm: abc", "robots[0].geometry.upper_arm"},
      {"bad_name", "name: left", "name: \"le ft\"", "robots[0].name"},
      {"bad_layout", "layout: 4d", "layout: 3d", "table.layout"},
      {"bad_symmetry", "symmetry: auto", "symmetry: on", "table.symmetry"},
      {"negative_threshold", "threshold: 0", "threshold: -1", "table.threshold"},
      {"bad_split", "symmetry: auto", "symmetry: auto\n  split: \"z,w\"", "table.split"},
      {"both_yaws", "yaw_deg: 0", "yaw_deg: 0\n      yaw: 0", "robots[0].mount"},
      {"bad_pairs", "pairs: auto", "pairs: all", "pairs"},
      {"one_robot_pair", "pairs: auto", "pairs: [[left]]", "pairs: matches 0 oneOf"},
      {"nan", "plate_radius: 0.060", "plate_radius: .nan", "robots[0].geometry.plate_radius"},
  };
  YamlSchemaCheck check(schema_);
  const std::string base = ReadFile(kSource + "/configs/two_delta.yaml");
  for (const Case& c : cases) {
    std::string text = base;
    size_t pos = text.find(c.find);
    ASSERT_NE(pos, std::string::npos) << c.name;
    text.replace(pos, std::string(c.find).size(), c.replace);
    std::vector<std::string> errors;
    EXPECT_FALSE(check.Check(YAML::Load(text), &errors)) << c.name;
    bool named = false;
    for (const std::string& e : errors) named = named || e.rfind(c.error_path, 0) == 0;
    EXPECT_TRUE(named) << c.name << ": " << (errors.empty() ? "no errors" : errors.front());
    // The loader rejects each of these too.
    EXPECT_FALSE(ParseCellConfig(text, "x.yaml").ok()) << c.name;
  }
}

TEST_F(SchemaTest, DocumentedKeysEqualAcceptedKeys) {
  YamlSchemaCheck check(schema_);
  const std::set<std::string> documented = check.DocumentedKeys();
  const std::vector<std::string> list = AcceptedConfigKeys();
  const std::set<std::string> accepted(list.begin(), list.end());
  for (const std::string& k : accepted)
    EXPECT_EQ(documented.count(k), 1u) << "accepted by the loader, not in the schema: " << k;
  for (const std::string& k : documented)
    EXPECT_EQ(accepted.count(k), 1u) << "in the schema, not accepted by the loader: " << k;
  EXPECT_GE(accepted.size(), 25u);  // a walk that found nothing would pass the loops above
}

// Removes key `parts.back()` at every place the path reaches; "a[]" walks a list.
int RemoveAll(YAML::Node node, const std::vector<std::string>& parts, size_t i) {
  std::string part = parts[i];
  const bool list = part.size() > 2 && part.compare(part.size() - 2, 2, "[]") == 0;
  if (list) part.resize(part.size() - 2);
  const YAML::Node& view = node;
  if (!node.IsMap() || !view[part]) return 0;
  if (i + 1 == parts.size()) return node.remove(part) ? 1 : 0;
  YAML::Node child = node[part];
  if (!list) return RemoveAll(child, parts, i + 1);
  int n = 0;
  for (size_t k = 0; k < child.size(); ++k) n += RemoveAll(child[k], parts, i + 1);
  return n;
}

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream s(path);
  for (std::string p; std::getline(s, p, '.');) parts.push_back(p);
  return parts;
}

// The first instance of a documented path: "robots[].tools[].center" ->
// "robots[0].tools[0].center".
std::string FirstInstance(std::string path) {
  for (size_t p; (p = path.find("[]")) != std::string::npos;) path.replace(p, 2, "[0]");
  return path;
}

TEST_F(SchemaTest, RequiredKeysAreWhatTheLoaderRequires) {
  YamlSchemaCheck check(schema_);
  const std::set<std::string> required = check.RequiredKeys();
  int tested_required = 0;
  std::set<std::string> untested;
  for (const std::string& key : check.DocumentedKeys()) {
    untested.insert(key);
    for (const char* file : kShipped) {
      YAML::Node doc = YAML::LoadFile(kSource + "/configs/" + file);
      if (RemoveAll(doc, Split(key), 0) == 0) continue;  // key not used in this file
      YAML::Emitter out;
      out << doc;
      ASSERT_TRUE(out.good()) << out.GetLastError();
      Result<CellConfig> r = ParseCellConfig(out.c_str(), file);
      untested.erase(key);
      if (required.count(key)) {
        ++tested_required;
        ASSERT_FALSE(r.ok()) << "schema requires " << key << ", loader accepts it missing";
        EXPECT_NE(r.status().message().find(FirstInstance(key) + ": missing required key"),
                  std::string::npos)
            << key << ": " << r.status().message();
      } else {
        EXPECT_TRUE(r.ok()) << "schema says " << key << " is optional: " << r.status().message();
      }
      break;  // one file per key is enough
    }
  }
  // Every required key appears in the shipped configs, and every optional
  // one but these two (config_test covers them: YawConversionAndDefault,
  // TableSection).
  EXPECT_EQ(tested_required, static_cast<int>(required.size()));
  EXPECT_EQ(untested, (std::set<std::string>{"robots[].mount.yaw", "table.split"}));
}

TEST_F(SchemaTest, EmittedShippedConfigsStillLoad) {
  // RequiredKeysAreWhatTheLoaderRequires relies on emit + parse round trips.
  for (const char* file : kShipped) {
    YAML::Node doc = YAML::LoadFile(kSource + "/configs/" + file);
    YAML::Emitter out;
    out << doc;
    Result<CellConfig> r = ParseCellConfig(out.c_str(), file);
    ASSERT_TRUE(r.ok()) << r.status().message() << "\n" << out.c_str();
    Result<CellConfig> orig = LoadCellConfig(kSource + "/configs/" + file);
    ASSERT_TRUE(orig.ok());
    EXPECT_EQ(ConfigHash(*r), ConfigHash(*orig)) << file;
  }
}

}  // namespace
}  // namespace ctab
