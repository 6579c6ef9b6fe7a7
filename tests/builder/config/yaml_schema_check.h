// Checks a YAML document against a JSON Schema (draft 2020-12), for tests.
// Implements the keywords schemas/cell.schema.json uses and reports any
// other keyword as unsupported, so a rule can never silently pass.
//
// YAML scalars are typed as the YAML core schema resolves them: quoted =
// string; plain true/false = boolean; plain integers and decimals = number
// (integer when integral); ~, null or nothing = null; anything else = string.
#ifndef CTAB_TESTS_BUILDER_CONFIG_YAML_SCHEMA_CHECK_H_
#define CTAB_TESTS_BUILDER_CONFIG_YAML_SCHEMA_CHECK_H_

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "tests/builder/config/json_reader.h"

namespace ctab::testing {

class YamlSchemaCheck {
 public:
  explicit YamlSchemaCheck(const Json& schema) : root_(schema) {}

  // Appends "<path>: <problem>" for every violation; true if there is none.
  bool Check(const YAML::Node& doc, std::vector<std::string>* errors) const;

  // Every property path the schema documents, as "robots[].geometry.upper_arm".
  std::set<std::string> DocumentedKeys() const;
  // The documented paths some "required" list names.
  std::set<std::string> RequiredKeys() const;
  // Keywords found in the schema that Check() does not implement.
  std::set<std::string> UnsupportedKeywords() const;

 private:
  const Json* Resolve(const std::string& ref) const;
  void CheckNode(const YAML::Node& n, const Json& schema, const std::string& path,
                 std::vector<std::string>* errors) const;
  void Walk(const Json& schema, const std::string& prefix, std::set<std::string>* documented,
            std::set<std::string>* required, int depth) const;

  const Json& root_;
};

}  // namespace ctab::testing

#endif  // CTAB_TESTS_BUILDER_CONFIG_YAML_SCHEMA_CHECK_H_
