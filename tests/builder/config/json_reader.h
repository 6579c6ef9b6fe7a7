// A small JSON reader for tests (schemas/cell.schema.json): RFC 8259 values
// into a tree. Not a library: no streaming, errors as a message with offset.
#ifndef CTAB_TESTS_BUILDER_CONFIG_JSON_READER_H_
#define CTAB_TESTS_BUILDER_CONFIG_JSON_READER_H_

#include <string>
#include <utility>
#include <vector>

namespace ctab::testing {

struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<Json> array;
  std::vector<std::pair<std::string, Json>> object;  // in file order

  bool is(Type t) const { return type == t; }
  // Member `key` of an object, or nullptr.
  const Json* Find(const std::string& key) const;
};

// Parses `text`; on failure returns false and sets *error ("offset N: ...").
bool ParseJson(const std::string& text, Json* out, std::string* error);

}  // namespace ctab::testing

#endif  // CTAB_TESTS_BUILDER_CONFIG_JSON_READER_H_
