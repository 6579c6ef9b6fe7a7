// Loads and validates the batch manifest (manifest.h).
//
// The manifest is walked by hand like a cell config: every mapping checked
// against the keys it may hold, every error with its line. A variant with
// overrides is resolved on the YAML tree of its base config (loaded afresh
// for each variant, so no variant sees another's edits): the overridden
// keys are removed and re-inserted, never assigned in place, because
// assigning to a yaml-cpp node that an alias shares would change every
// robot that aliases it. The tree is emitted and that text parsed by the
// config loader, which keeps the one definition of a valid config there.
#include "builder/batch/manifest.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace ctab {
namespace {

namespace fs = std::filesystem;

// Names that become part of file names and catalogue keys.
constexpr size_t kMaxNameLength = 100;
constexpr size_t kMaxPathLength = 4096;
// What the config loader calls the resolved text; stripped from its messages.
constexpr char kResolvedSource[] = "(resolved config)";

int LineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 1;
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// User text echoed in one-line messages: printable, bounded.
std::string Quote(const std::string& s) {
  constexpr size_t kMaxEcho = 40;
  std::string out = "'";
  for (size_t i = 0; i < s.size() && i < kMaxEcho; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMaxEcho) out += "...";
  out += '\'';
  return out;
}

bool IsValidName(const std::string& s) {
  if (s.empty() || s.size() > kMaxNameLength) return false;
  for (char c : s) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

Result<std::string> ReadBounded(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open " + what);
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > kMaxManifestBytes) {
      return Status::InvalidArgument(path + ": " + what + " larger than " +
                                     std::to_string(kMaxManifestBytes) + " bytes");
    }
  }
  if (in.bad()) return Status::IoError(path + ": read failed");
  return text;
}

struct Entry {
  YAML::Node key;
  YAML::Node value;
};
using Members = std::map<std::string, Entry>;

// A config file, read and validated once however many variants use it.
struct LoadedConfig {
  std::string text;
  Result<CellConfig> config = Status::Internal("not loaded");
};

class ManifestParser {
 public:
  ManifestParser(std::string source, std::string base_dir)
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {}

  Result<Manifest> Parse(const std::string& text);

 private:
  Status Error(int line, const std::string& path, const std::string& message) const {
    return Status::InvalidArgument(source_ + ":" + std::to_string(line) + ": " +
                                   (path.empty() ? std::string("(document)") : path) + ": " +
                                   message);
  }
  Status Error(const YAML::Node& n, const std::string& path, const std::string& message) const {
    return Error(LineOf(n), path, message);
  }
  Status ReadMap(const YAML::Node& n, const std::string& path,
                 std::initializer_list<const char*> allowed,
                 std::initializer_list<const char*> required, Members* out) const;
  Status ReadName(const YAML::Node& n, const std::string& path, std::string* out) const;
  Status ReadPath(const YAML::Node& n, const std::string& path, std::string* out) const;
  Result<const LoadedConfig*> Config(const std::string& file, const YAML::Node& at,
                                     const std::string& path);
  Status ReadCell(const YAML::Node& n, const std::string& path, Manifest* manifest);
  Status ReadVariant(const YAML::Node& n, const std::string& path, const std::string& cell_name,
                     const std::string& base_file, const YAML::Node& base_at, ManifestTable* table);
  Status Resolve(const Members& overrides, const std::string& cell_name, const YAML::Node& at,
                 const std::string& path, const LoadedConfig& base, ManifestTable* table) const;

  std::string source_;
  std::string base_dir_;
  std::map<std::string, LoadedConfig> configs_;
};

Status ManifestParser::ReadMap(const YAML::Node& n, const std::string& path,
                               std::initializer_list<const char*> allowed,
                               std::initializer_list<const char*> required, Members* out) const {
  std::string names;
  for (const char* a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
  if (!n.IsMap()) return Error(n, path, "must be a mapping with keys " + names);
  out->clear();
  for (auto it = n.begin(); it != n.end(); ++it) {
    if (!it->first.IsScalar()) return Error(it->first, path, "keys must be plain names");
    const std::string key = it->first.Scalar();
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      return Error(it->first, Join(path, key), "unknown key " + Quote(key) + "; allowed: " + names);
    }
    if (const auto seen = out->find(key); seen != out->end()) {
      return Error(
          it->first, Join(path, key),
          "duplicate key (first at line " + std::to_string(LineOf(seen->second.key)) + ")");
    }
    (*out)[key] = Entry{it->first, it->second};
  }
  for (const char* r : required) {
    if (out->find(r) == out->end()) return Error(n, Join(path, r), "missing required key");
  }
  return Status::Ok();
}

Status ManifestParser::ReadName(const YAML::Node& n, const std::string& path,
                                std::string* out) const {
  if (!n.IsScalar()) return Error(n, path, "must be a name");
  *out = n.Scalar();
  if (!IsValidName(*out)) {
    return Error(n, path,
                 "must match [A-Za-z0-9_.-]+, at most " + std::to_string(kMaxNameLength) +
                     " characters, got " + Quote(*out));
  }
  return Status::Ok();
}

Status ManifestParser::ReadPath(const YAML::Node& n, const std::string& path,
                                std::string* out) const {
  if (!n.IsScalar() || n.Scalar().empty()) return Error(n, path, "must be a file path");
  const std::string& p = n.Scalar();
  if (p.size() > kMaxPathLength) return Error(n, path, "path longer than 4096 characters");
  if (p.find('\0') != std::string::npos) return Error(n, path, "path contains a NUL byte");
  const fs::path given(p);
  *out = (given.is_absolute() || base_dir_.empty() ? given : fs::path(base_dir_) / given)
             .lexically_normal()
             .string();
  return Status::Ok();
}

Result<const LoadedConfig*> ManifestParser::Config(const std::string& file, const YAML::Node& at,
                                                   const std::string& path) {
  auto [it, fresh] = configs_.try_emplace(file);
  LoadedConfig& c = it->second;
  if (fresh) {
    Result<std::string> text = ReadBounded(file, "config file");
    if (text.ok()) {
      c.text = std::move(text.value());
      c.config = ParseCellConfig(c.text, file);
    } else {
      c.config = text.status();
    }
  }
  if (!c.config.ok()) return Error(at, path, c.config.status().message());
  return &c;
}

// Where in the manifest an error of the resolved config belongs: the
// override its key path falls under, else the variant itself.
const YAML::Node* OverrideFor(const std::string& config_path, const Members& overrides,
                              const YAML::Node& variant) {
  auto starts = [&](const char* prefix) { return config_path.rfind(prefix, 0) == 0; };
  const char* key = nullptr;
  if (starts("grid")) key = "grid";
  if (starts("table")) key = "table";
  if (starts("cell")) key = "cell";
  if (starts("robots[") && config_path.find(".tools") != std::string::npos) key = "tools";
  if (key != nullptr) {
    if (const auto it = overrides.find(key); it != overrides.end()) return &it->second.key;
  }
  return &variant;
}

Status ManifestParser::Resolve(const Members& overrides, const std::string& cell_name,
                               const YAML::Node& at, const std::string& path,
                               const LoadedConfig& base, ManifestTable* table) const {
  YAML::Node root = YAML::Load(base.text);  // afresh: see the top of the file
  if (!cell_name.empty()) {
    root.remove("cell");
    root.force_insert("cell", cell_name);
  }
  if (const auto it = overrides.find("grid"); it != overrides.end()) {
    root.remove("grid");
    root.force_insert("grid", it->second.value);
  }
  if (const auto it = overrides.find("table"); it != overrides.end()) {
    const YAML::Node& over = it->second.value;
    if (!over.IsMap()) return Error(it->second.key, Join(path, "table"), "must be a mapping");
    YAML::Node merged(YAML::NodeType::Map);
    const YAML::Node old = root["table"];
    if (old.IsMap()) {
      for (auto e = old.begin(); e != old.end(); ++e) {
        if (!over[e->first.Scalar()]) merged.force_insert(e->first, e->second);
      }
    }
    for (auto e = over.begin(); e != over.end(); ++e) merged.force_insert(e->first, e->second);
    root.remove("table");
    root.force_insert("table", merged);
  }
  if (const auto it = overrides.find("tools"); it != overrides.end()) {
    const std::string tp = Join(path, "tools");
    const YAML::Node& over = it->second.value;
    if (!over.IsMap()) {
      return Error(it->second.key, tp, "must be a mapping from robot name to a list of tools");
    }
    YAML::Node robots = root["robots"];
    std::string names;
    for (size_t i = 0; i < robots.size(); ++i) {
      names += (i ? ", " : "") + robots[i]["name"].Scalar();
    }
    for (auto e = over.begin(); e != over.end(); ++e) {
      const std::string name = e->first.IsScalar() ? e->first.Scalar() : "";
      bool found = false;
      for (size_t i = 0; i < robots.size(); ++i) {
        YAML::Node robot = robots[i];
        if (robot["name"].Scalar() != name) continue;
        found = true;
        robot.remove("tools");
        const bool none = e->second.IsNull() || (e->second.IsSequence() && e->second.size() == 0);
        if (!none) robot.force_insert("tools", e->second);
      }
      if (!found) {
        return Error(e->first, Join(tp, name),
                     "no robot named " + Quote(name) + " in " + base.config->source +
                         " (robots: " + names + ")");
      }
    }
  }
  YAML::Emitter out;
  out << root;
  if (!out.good())
    return Error(at, path, "cannot write the resolved config: " + out.GetLastError());
  table->resolved_yaml = std::string(out.c_str()) + "\n";
  Result<CellConfig> config = ParseCellConfig(table->resolved_yaml, kResolvedSource);
  if (!config.ok()) {
    // "(resolved config):LINE: PATH: MESSAGE": keep PATH: MESSAGE, which
    // name the key in config terms; the line is the override's.
    std::string message = config.status().message();
    const std::string prefix = std::string(kResolvedSource) + ":";
    if (message.rfind(prefix, 0) == 0) {
      const size_t colon = message.find(": ", prefix.size());
      if (colon != std::string::npos) message = message.substr(colon + 2);
    }
    const std::string config_path = message.substr(0, message.find(": "));
    return Error(*OverrideFor(config_path, overrides, at), path,
                 "the config with these overrides is invalid: " + message);
  }
  table->config = std::move(config.value());
  table->config.source = base.config->source;
  return Status::Ok();
}

Status ManifestParser::ReadVariant(const YAML::Node& n, const std::string& path,
                                   const std::string& cell_name, const std::string& base_file,
                                   const YAML::Node& base_at, ManifestTable* table) {
  Members m;
  CTAB_RETURN_IF_ERROR(
      ReadMap(n, path, {"name", "config", "tools", "grid", "table"}, {"name"}, &m));
  CTAB_RETURN_IF_ERROR(ReadName(m["name"].value, Join(path, "name"), &table->variant));
  table->where = source_ + ":" + std::to_string(LineOf(n));
  m.erase("name");
  if (const auto own = m.find("config"); own != m.end()) {
    for (const char* k : {"tools", "grid", "table"}) {
      if (const auto o = m.find(k); o != m.end()) {
        return Error(o->second.key, Join(path, k),
                     "a variant with its own config takes no overrides (edit that file, or "
                     "override the cell's base config instead)");
      }
    }
    std::string file;
    CTAB_RETURN_IF_ERROR(ReadPath(own->second.value, Join(path, "config"), &file));
    Result<const LoadedConfig*> c = Config(file, own->second.value, Join(path, "config"));
    if (!c.ok()) return c.status();
    if (!cell_name.empty() && c.value()->config->cell != cell_name) {
      return Error(
          own->second.value, Join(path, "config"),
          file + " is for cell " + Quote(c.value()->config->cell) + ", not " + Quote(cell_name));
    }
    table->config_source = file;
    table->plain = true;
    table->resolved_yaml = c.value()->text;
    table->config = c.value()->config.value();
    return Status::Ok();
  }
  if (base_file.empty()) {
    return Error(n, path, "no config: give the variant a config, or the cell a base config");
  }
  Result<const LoadedConfig*> base = Config(base_file, base_at, path);
  if (!base.ok()) return base.status();
  table->config_source = base_file;
  if (m.empty() && (cell_name.empty() || cell_name == base.value()->config->cell)) {
    table->plain = true;
    table->resolved_yaml = base.value()->text;
    table->config = base.value()->config.value();
    return Status::Ok();
  }
  return Resolve(m, cell_name, n, path, *base.value(), table);
}

Status ManifestParser::ReadCell(const YAML::Node& n, const std::string& path, Manifest* manifest) {
  Members m;
  CTAB_RETURN_IF_ERROR(ReadMap(n, path, {"cell", "config", "variants"}, {}, &m));
  std::string cell_name, base_file;
  if (const auto c = m.find("cell"); c != m.end()) {
    CTAB_RETURN_IF_ERROR(ReadName(c->second.value, Join(path, "cell"), &cell_name));
  }
  YAML::Node base_at = n;
  if (const auto c = m.find("config"); c != m.end()) {
    CTAB_RETURN_IF_ERROR(ReadPath(c->second.value, Join(path, "config"), &base_file));
    base_at = c->second.value;
    // Errors of the base itself are the cell's, whatever variant meets them.
    Result<const LoadedConfig*> base = Config(base_file, base_at, Join(path, "config"));
    if (!base.ok()) return base.status();
  }
  std::vector<ManifestTable> tables;
  if (const auto v = m.find("variants"); v != m.end()) {
    const YAML::Node& list = v->second.value;
    const std::string vp = Join(path, "variants");
    if (!list.IsSequence() || list.size() == 0) {
      return Error(v->second.key, vp, "must be a non-empty list of variants");
    }
    if (list.size() > kMaxVariantsPerCell) {
      return Error(v->second.key, vp,
                   "at most " + std::to_string(kMaxVariantsPerCell) + " variants per cell, got " +
                       std::to_string(list.size()));
    }
    for (size_t i = 0; i < list.size(); ++i) {
      ManifestTable t;
      CTAB_RETURN_IF_ERROR(ReadVariant(list[i], Index(vp, i), cell_name, base_file, base_at, &t));
      tables.push_back(std::move(t));
    }
  } else {
    if (base_file.empty()) return Error(n, Join(path, "config"), "missing required key");
    YAML::Node implicit(YAML::NodeType::Map);
    implicit["name"] = "default";
    ManifestTable t;
    CTAB_RETURN_IF_ERROR(ReadVariant(implicit, path, cell_name, base_file, base_at, &t));
    t.where = source_ + ":" + std::to_string(LineOf(n));
    tables.push_back(std::move(t));
  }
  for (ManifestTable& t : tables) {
    t.cell = t.config.cell;
    if (t.cell.size() > kMaxNameLength) {
      return Error(n, path,
                   "cell name longer than " + std::to_string(kMaxNameLength) +
                       " characters: give a shorter one with 'cell:'");
    }
    for (const ManifestTable& seen : manifest->tables) {
      if (seen.cell == t.cell && seen.variant == t.variant) {
        return Status::InvalidArgument(t.where + ": " + path + ": cell " + Quote(t.cell) +
                                       " variant " + Quote(t.variant) + " is listed twice (also " +
                                       seen.where + ")");
      }
    }
    manifest->tables.push_back(std::move(t));
  }
  return Status::Ok();
}

Result<Manifest> ManifestParser::Parse(const std::string& text) {
  if (text.size() > kMaxManifestBytes) {
    return Error(1, "", "manifest larger than " + std::to_string(kMaxManifestBytes) + " bytes");
  }
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::DeepRecursion& e) {
    return Error(e.mark.is_null() ? 1 : e.mark.line + 1, "", "YAML nested too deeply");
  } catch (const YAML::Exception& e) {
    return Error(e.mark.is_null() ? 1 : e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  if (docs.empty()) return Error(1, "", "empty manifest");
  if (docs.size() > 1) return Error(LineOf(docs[1]), "", "more than one YAML document");
  Members top;
  CTAB_RETURN_IF_ERROR(ReadMap(docs[0], "", {"line", "cells"}, {"cells"}, &top));
  Manifest manifest;
  manifest.path = source_;
  if (const auto l = top.find("line"); l != top.end()) {
    CTAB_RETURN_IF_ERROR(ReadName(l->second.value, "line", &manifest.line));
  }
  const Entry& cells = top["cells"];
  if (!cells.value.IsSequence() || cells.value.size() == 0) {
    return Error(cells.key, "cells", "must be a non-empty list of cells");
  }
  if (cells.value.size() > kMaxManifestCells) {
    return Error(cells.key, "cells",
                 "at most " + std::to_string(kMaxManifestCells) + " cells, got " +
                     std::to_string(cells.value.size()));
  }
  for (size_t i = 0; i < cells.value.size(); ++i) {
    CTAB_RETURN_IF_ERROR(ReadCell(cells.value[i], Index("cells", i), &manifest));
    if (manifest.tables.size() > kMaxManifestTables) {
      return Error(cells.value[i], Index("cells", i),
                   "more than " + std::to_string(kMaxManifestTables) + " tables in the manifest");
    }
  }
  return manifest;
}

}  // namespace

Result<Manifest> ParseManifest(const std::string& text, const std::string& source,
                               const std::string& base_dir) {
  // Nothing may escape a library API; yaml-cpp throws on more than syntax.
  try {
    ManifestParser parser(source, base_dir);
    return parser.Parse(text);
  } catch (const std::exception& e) {
    return Status::InvalidArgument(source + ":1: (document): cannot read manifest: " + e.what());
  } catch (...) {
    return Status::InvalidArgument(source + ":1: (document): cannot read manifest");
  }
}

Result<Manifest> LoadManifest(const std::string& path) {
  Result<std::string> text = ReadBounded(path, "manifest");
  if (!text.ok()) return text.status();
  return ParseManifest(text.value(), path, fs::path(path).parent_path().string());
}

}  // namespace ctab
