#include "tests/builder/config/yaml_schema_check.h"

#include <cmath>
#include <cstdlib>
#include <regex>

namespace ctab::testing {
namespace {

enum class YType { kNull, kBool, kInteger, kNumber, kString, kArray, kObject, kOther };

struct Scalar {
  YType type = YType::kOther;
  double number = 0;
  std::string text;
};

Scalar Classify(const YAML::Node& n) {
  Scalar s;
  if (n.IsNull()) {
    s.type = YType::kNull;
    return s;
  }
  if (n.IsSequence()) {
    s.type = YType::kArray;
    return s;
  }
  if (n.IsMap()) {
    s.type = YType::kObject;
    return s;
  }
  if (!n.IsScalar()) return s;
  s.text = n.Scalar();
  if (n.Tag() == "!") {
    s.type = YType::kString;
    return s;
  }
  static const std::regex kBool("true|True|TRUE|false|False|FALSE");
  static const std::regex kInt("[-+]?[0-9]+");
  static const std::regex kFloat("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  static const std::regex kSpecial("[-+]?\\.(inf|Inf|INF)|\\.(nan|NaN|NAN)");
  if (std::regex_match(s.text, kBool)) {
    s.type = YType::kBool;
  } else if (std::regex_match(s.text, kInt)) {
    s.type = YType::kInteger;
    s.number = std::strtod(s.text.c_str(), nullptr);
  } else if (std::regex_match(s.text, kFloat) || std::regex_match(s.text, kSpecial)) {
    s.type = YType::kNumber;
    s.number = std::strtod(s.text.c_str(), nullptr);
    if (s.text.find("nan") != std::string::npos || s.text.find("NaN") != std::string::npos ||
        s.text.find("NAN") != std::string::npos)
      s.number = NAN;
    else if (std::regex_match(s.text, kSpecial))
      s.number = s.text[0] == '-' ? -INFINITY : INFINITY;
    if (std::isfinite(s.number) && s.number == std::floor(s.number)) s.type = YType::kInteger;
  } else {
    s.type = YType::kString;
  }
  return s;
}

bool TypeMatches(const Scalar& s, const std::string& t) {
  if (t == "null") return s.type == YType::kNull;
  if (t == "boolean") return s.type == YType::kBool;
  if (t == "integer") return s.type == YType::kInteger;
  if (t == "number") return s.type == YType::kInteger || s.type == YType::kNumber;
  if (t == "string") return s.type == YType::kString;
  if (t == "array") return s.type == YType::kArray;
  if (t == "object") return s.type == YType::kObject;
  return false;
}

bool Equals(const Scalar& s, const Json& v) {
  if (v.is(Json::Type::kString)) return s.type == YType::kString && s.text == v.string;
  if (v.is(Json::Type::kNumber))
    return (s.type == YType::kInteger || s.type == YType::kNumber) && s.number == v.number;
  if (v.is(Json::Type::kNull)) return s.type == YType::kNull;
  if (v.is(Json::Type::kBool))
    return s.type == YType::kBool && (s.text[0] == 't' || s.text[0] == 'T') == v.boolean;
  return false;  // arrays/objects as enum values: not used by our schema
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

const std::set<std::string> kSupported = {"$schema",    "$id",         "$defs",
                                          "title",      "description", "type",
                                          "properties", "required",    "additionalProperties",
                                          "items",      "minItems",    "maxItems",
                                          "enum",       "const",       "pattern",
                                          "minimum",    "maximum",     "exclusiveMinimum",
                                          "$ref",       "oneOf",       "anyOf",
                                          "not"};

void FindUnsupported(const Json& s, std::set<std::string>* out, bool is_schema) {
  if (s.is(Json::Type::kArray)) {
    for (const Json& e : s.array) FindUnsupported(e, out, is_schema);
    return;
  }
  if (!s.is(Json::Type::kObject)) return;
  for (const auto& [k, v] : s.object) {
    if (!is_schema) {  // a map of name -> schema ($defs, properties)
      FindUnsupported(v, out, true);
      continue;
    }
    if (kSupported.count(k) == 0) out->insert(k);
    if (k == "additionalProperties" && !(v.is(Json::Type::kBool) && !v.boolean))
      out->insert("additionalProperties (other than false)");
    if (k == "properties" || k == "$defs") FindUnsupported(v, out, false);
    if (k == "items" || k == "not" || k == "oneOf" || k == "anyOf") FindUnsupported(v, out, true);
  }
}

}  // namespace

const Json* YamlSchemaCheck::Resolve(const std::string& ref) const {
  const std::string kPrefix = "#/$defs/";
  if (ref.rfind(kPrefix, 0) != 0) return nullptr;
  const Json* defs = root_.Find("$defs");
  return defs ? defs->Find(ref.substr(kPrefix.size())) : nullptr;
}

void YamlSchemaCheck::CheckNode(const YAML::Node& n, const Json& schema, const std::string& path,
                                std::vector<std::string>* errors) const {
  const std::string where = path.empty() ? "(document)" : path;
  auto fail = [&](const std::string& m) { errors->push_back(where + ": " + m); };
  if (const Json* ref = schema.Find("$ref")) {
    const Json* target = Resolve(ref->string);
    if (target == nullptr) return fail("unresolvable $ref " + ref->string);
    CheckNode(n, *target, path, errors);
  }
  const Scalar s = Classify(n);
  if (const Json* type = schema.Find("type")) {
    bool ok = false;
    if (type->is(Json::Type::kString)) ok = TypeMatches(s, type->string);
    for (const Json& t : type->array) ok = ok || TypeMatches(s, t.string);
    if (!ok) return fail("wrong type");
  }
  if (const Json* e = schema.Find("enum")) {
    bool ok = false;
    for (const Json& v : e->array) ok = ok || Equals(s, v);
    if (!ok) fail("not one of the enum values: '" + s.text + "'");
  }
  if (const Json* c = schema.Find("const"); c != nullptr && !Equals(s, *c))
    fail("not the const value");
  if (const Json* p = schema.Find("pattern");
      p != nullptr && s.type == YType::kString && !std::regex_search(s.text, std::regex(p->string)))
    fail("'" + s.text + "' does not match " + p->string);
  const bool numeric = s.type == YType::kInteger || s.type == YType::kNumber;
  if (numeric) {
    if (!std::isfinite(s.number)) fail("not finite");
    if (const Json* m = schema.Find("minimum"); m != nullptr && !(s.number >= m->number))
      fail("below minimum");
    if (const Json* m = schema.Find("maximum"); m != nullptr && !(s.number <= m->number))
      fail("above maximum");
    if (const Json* m = schema.Find("exclusiveMinimum"); m != nullptr && !(s.number > m->number))
      fail("not above exclusiveMinimum");
  }
  if (s.type == YType::kObject) {
    const Json* props = schema.Find("properties");
    const Json* extra = schema.Find("additionalProperties");
    const bool closed = extra != nullptr && extra->is(Json::Type::kBool) && !extra->boolean;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.Scalar();
      const Json* sub = props ? props->Find(key) : nullptr;
      if (sub == nullptr) {
        if (closed) fail("key '" + key + "' not allowed");
        continue;
      }
      CheckNode(it->second, *sub, Join(path, key), errors);
    }
    if (const Json* req = schema.Find("required"))
      for (const Json& k : req->array)
        if (!n[k.string]) fail("missing required '" + k.string + "'");
  }
  if (s.type == YType::kArray) {
    if (const Json* m = schema.Find("minItems"); m != nullptr && n.size() < m->number)
      fail("fewer than minItems");
    if (const Json* m = schema.Find("maxItems"); m != nullptr && n.size() > m->number)
      fail("more than maxItems");
    if (const Json* items = schema.Find("items"))
      for (size_t i = 0; i < n.size(); ++i)
        CheckNode(n[i], *items, path + "[" + std::to_string(i) + "]", errors);
  }
  if (const Json* one = schema.Find("oneOf")) {
    int passing = 0;
    for (const Json& branch : one->array) {
      std::vector<std::string> sub;
      CheckNode(n, branch, path, &sub);
      passing += sub.empty();
    }
    if (passing != 1) fail("matches " + std::to_string(passing) + " oneOf branches, not 1");
  }
  if (const Json* any = schema.Find("anyOf")) {
    bool ok = false;
    for (const Json& branch : any->array) {
      std::vector<std::string> sub;
      CheckNode(n, branch, path, &sub);
      ok = ok || sub.empty();
    }
    if (!ok) fail("matches no anyOf branch");
  }
  if (const Json* no = schema.Find("not")) {
    std::vector<std::string> sub;
    CheckNode(n, *no, path, &sub);
    if (sub.empty()) fail("matches a 'not' schema");
  }
}

bool YamlSchemaCheck::Check(const YAML::Node& doc, std::vector<std::string>* errors) const {
  size_t before = errors->size();
  CheckNode(doc, root_, "", errors);
  return errors->size() == before;
}

void YamlSchemaCheck::Walk(const Json& schema, const std::string& prefix,
                           std::set<std::string>* documented, std::set<std::string>* required,
                           int depth) const {
  if (depth > 32) return;  // the schema is not recursive; a cycle would be a bug there
  if (const Json* ref = schema.Find("$ref"))
    if (const Json* t = Resolve(ref->string)) Walk(*t, prefix, documented, required, depth + 1);
  if (const Json* props = schema.Find("properties"))
    for (const auto& [k, sub] : props->object) {
      documented->insert(Join(prefix, k));
      Walk(sub, Join(prefix, k), documented, required, depth + 1);
    }
  if (const Json* req = schema.Find("required"))
    for (const Json& k : req->array) required->insert(Join(prefix, k.string));
  if (const Json* items = schema.Find("items"))
    Walk(*items, prefix + "[]", documented, required, depth + 1);
  for (const char* k : {"oneOf", "anyOf"})
    if (const Json* branches = schema.Find(k))
      for (const Json& b : branches->array) Walk(b, prefix, documented, required, depth + 1);
}

std::set<std::string> YamlSchemaCheck::DocumentedKeys() const {
  std::set<std::string> documented, required;
  Walk(root_, "", &documented, &required, 0);
  return documented;
}

std::set<std::string> YamlSchemaCheck::RequiredKeys() const {
  std::set<std::string> documented, required;
  Walk(root_, "", &documented, &required, 0);
  return required;
}

std::set<std::string> YamlSchemaCheck::UnsupportedKeywords() const {
  std::set<std::string> out;
  FindUnsupported(root_, &out, true);
  return out;
}

}  // namespace ctab::testing
