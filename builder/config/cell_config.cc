// Loads and validates the cell config of docs/cell-model.md Section 1.
//
// The YAML is parsed by yaml-cpp into a node tree, which this file walks by
// hand: every mapping is checked against a key table (unknown and duplicate
// keys are errors), every scalar is converted by our own strict parsers (not
// yaml-cpp's as<T>(), which accepts ".nan" and ".inf" and throws on junk), and
// every error carries the node's Mark() line. yaml-cpp throws on syntax
// errors; those are caught here and turned into a Status with their line.
#include "builder/config/cell_config.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

#include "builder/config/config_keys.h"
#include "builder/config/reachability.h"
#include "common/grid.h"

namespace ctab {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Smallest workspace cell edge accepted, metres. A micrometre is far below
// any real cell (centimetres) yet keeps the grid mapping (common/grid.h)
// well conditioned: min + (max - min) * j / n stays strictly increasing.
constexpr double kMinCellSize = 1e-6;

// Limits of the workspace reachability proof (ProveBoxReachable). A piece
// of the box 1 um across that still cannot be certified lies within about a
// micrometre of the reach limit, far inside any mechanical tolerance: such a
// workspace is rejected rather than trusted. 2^20 pieces cost ~0.1 s.
constexpr double kReachProofMinEdge = 1e-6;
constexpr int kReachProofMaxBoxes = 1 << 20;

// ---------------------------------------------------------------------------
// Error reporting.

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

int LineOf(const YAML::Node& n) {
  YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 1;  // yaml-cpp lines are 0-based
}

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

// User text made safe for one-line messages: non-printable bytes become '?'.
std::string Printable(const std::string& s) {
  constexpr size_t kMaxEcho = 40;  // keep one-line messages one line
  std::string out;
  for (size_t i = 0; i < s.size() && i < kMaxEcho; ++i) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMaxEcho) out += "...";
  return out;
}

// A short, printable echo of user text for messages.
std::string Quote(const std::string& s) {
  std::string out(1, '\'');  // built by appends: GCC 12 warns (-Wrestrict) on "'" + temp
  out += Printable(s);
  out += '\'';
  return out;
}


class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  Status Error(int line, const std::string& path, const std::string& message) const {
    return Status::InvalidArgument(source_ + ":" + std::to_string(line) + ": " +
                                   (path.empty() ? std::string("(document)") : path) + ": " +
                                   message);
  }
  Status Error(const YAML::Node& n, const std::string& path, const std::string& message) const {
    return Error(LineOf(n), path, message);
  }

  Result<CellConfig> Parse(const std::string& text);

 private:
  // A mapping whose keys were checked against a table.
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
  };
  struct MapView {
    YAML::Node node;
    std::string path;
    std::vector<Entry> entries;
    const Entry* Find(const std::string& key) const {
      for (const Entry& e : entries)
        if (e.key == key) return &e;
      return nullptr;
    }
  };

  Status ReadMap(const YAML::Node& n, const std::string& path, const std::string& table_prefix,
                 MapView* out) const;
  Status ReadDouble(const YAML::Node& n, const std::string& path, double* out) const;
  Status ReadPositive(const YAML::Node& n, const std::string& path, double* out) const;
  Status ReadUint(const YAML::Node& n, const std::string& path, uint64_t max, uint64_t* out) const;
  Status ReadScalarText(const YAML::Node& n, const std::string& path, const char* what,
                        std::string* out) const;
  Status ReadName(const YAML::Node& n, const std::string& path, std::string* out) const;
  // Errors about a whole value (wrong type or size) point at its key's line:
  // a block collection's own mark is its first element, a line later.
  Status ReadVec3(const Entry& e, const std::string& path, std::array<double, 3>* out,
                  std::array<YAML::Node, 3>* elems) const;
  Status ReadRobot(const YAML::Node& n, const std::string& path, RobotConfig* robot,
                   YAML::Node* workspace_node) const;
  Status ReadGeometry(const YAML::Node& n, const std::string& path, DeltaGeometry* g) const;
  Status ReadTools(const Entry& e, const std::string& path, std::vector<ToolBox>* tools) const;
  Status ReadMount(const YAML::Node& n, const std::string& path, Mount* mount) const;
  Status ReadWorkspace(const YAML::Node& n, const std::string& path, WorkspaceBox* ws) const;
  Status ReadGrid(const YAML::Node& n, const std::string& path,
                  std::array<uint32_t, 3>* grid) const;
  Status ReadTable(const YAML::Node& n, const std::string& path, TableOptions* table) const;
  Status ReadPairs(const Entry& e, const std::string& path, CellConfig* config) const;
  Status CheckReachable(const RobotConfig& robot, const std::array<uint32_t, 3>& grid,
                        const YAML::Node& workspace_node, const std::string& path) const;

  std::string source_;
};

Status Parser::ReadMap(const YAML::Node& n, const std::string& path,
                       const std::string& table_prefix, MapView* out) const {
  const KeyTable* table = FindKeyTable(table_prefix);
  if (table == nullptr) return Status::Internal("no key table for " + table_prefix);
  std::string allowed;
  for (size_t i = 0; i < table->count; ++i) {
    if (!allowed.empty()) allowed += ", ";
    allowed += table->rules[i].name;
  }
  if (!n.IsMap()) return Error(n, path, "must be a mapping with keys " + allowed);
  out->node = n;
  out->path = path;
  out->entries.clear();
  for (auto it = n.begin(); it != n.end(); ++it) {
    const YAML::Node key = it->first;
    const YAML::Node value = it->second;
    if (!key.IsScalar()) return Error(key, path, "keys must be plain names");
    const std::string name = key.Scalar();
    bool known = false;
    for (size_t i = 0; i < table->count; ++i) known = known || name == table->rules[i].name;
    if (!known) {
      std::string hint;
      if (name == "<<") {
        hint = " (YAML merge keys are not supported; alias the whole mapping instead)";
      } else if (const char* near = NearestKey(name, *table)) {
        hint = " (did you mean '" + std::string(near) + "'?)";
      }
      return Error(key, Join(path, Printable(name)),
                   "unknown key " + Quote(name) + hint + "; allowed: " + allowed);
    }
    for (const Entry& e : out->entries)
      if (e.key == name)
        return Error(key, Join(path, name),
                     "duplicate key (first at line " + std::to_string(LineOf(e.key_node)) + ")");
    out->entries.push_back({name, key, value});
  }
  for (size_t i = 0; i < table->count; ++i) {
    if (table->rules[i].required && out->Find(table->rules[i].name) == nullptr)
      return Error(n, Join(path, table->rules[i].name), "missing required key");
  }
  return Status::Ok();
}

bool IsYamlNonFinite(const std::string& s) {
  // YAML 1.1/1.2 spellings of NaN and infinity (yaml-cpp's as<double> takes them).
  static const char* const kSpellings[] = {".nan",  ".NaN",  ".NAN",  ".inf",  ".Inf",  ".INF",
                                           "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF"};
  for (const char* k : kSpellings)
    if (s == k) return true;
  return false;
}

Status Parser::ReadScalarText(const YAML::Node& n, const std::string& path, const char* what,
                              std::string* out) const {
  if (!n.IsScalar()) {
    std::string got = n.IsMap() ? "a mapping" : n.IsSequence() ? "a list" : "nothing";
    return Error(n, path, std::string("must be ") + what + ", got " + got);
  }
  *out = n.Scalar();
  return Status::Ok();
}

Status Parser::ReadDouble(const YAML::Node& n, const std::string& path, double* out) const {
  std::string text;
  CTAB_RETURN_IF_ERROR(ReadScalarText(n, path, "a number", &text));
  if (n.Tag() == "!")
    return Error(n, path, "must be a number, got the quoted string " + Quote(text));
  if (IsYamlNonFinite(text)) return Error(n, path, "must be finite, got " + Quote(text));
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;  // from_chars takes no '+'
  double v = 0;
  auto [ptr, ec] = std::from_chars(begin, end, v, std::chars_format::general);
  if (ec == std::errc::result_out_of_range)
    return Error(n, path, "number out of range: " + Quote(text));
  if (ec != std::errc() || ptr != end || begin == end)
    return Error(n, path, "must be a number, got " + Quote(text));
  if (!std::isfinite(v)) return Error(n, path, "must be finite, got " + Quote(text));
  *out = v == 0.0 ? 0.0 : v;  // -0 and 0 mean the same; keep ConfigHash blind to the sign
  return Status::Ok();
}

Status Parser::ReadPositive(const YAML::Node& n, const std::string& path, double* out) const {
  CTAB_RETURN_IF_ERROR(ReadDouble(n, path, out));
  if (!(*out > 0.0)) return Error(n, path, "must be > 0, got " + Quote(n.Scalar()));
  return Status::Ok();
}

Status Parser::ReadUint(const YAML::Node& n, const std::string& path, uint64_t max,
                        uint64_t* out) const {
  std::string text;
  CTAB_RETURN_IF_ERROR(ReadScalarText(n, path, "an integer", &text));
  if (n.Tag() == "!")
    return Error(n, path, "must be an integer, got the quoted string " + Quote(text));
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin != end && *begin == '-') return Error(n, path, "must be >= 0, got " + Quote(text));
  uint64_t v = 0;
  auto [ptr, ec] = std::from_chars(begin, end, v, 10);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && ptr == end && v > max))
    return Error(n, path, "must be at most " + std::to_string(max) + ", got " + Quote(text));
  if (ec != std::errc() || ptr != end || begin == end)
    return Error(n, path, "must be an integer, got " + Quote(text));
  *out = v;
  return Status::Ok();
}

bool IsValidName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

Status Parser::ReadName(const YAML::Node& n, const std::string& path, std::string* out) const {
  CTAB_RETURN_IF_ERROR(ReadScalarText(n, path, "a name", out));
  if (!IsValidName(*out)) return Error(n, path, "must match [A-Za-z0-9_.-]+, got " + Quote(*out));
  return Status::Ok();
}

Status Parser::ReadVec3(const Entry& entry, const std::string& path, std::array<double, 3>* out,
                        std::array<YAML::Node, 3>* elems) const {
  const YAML::Node& n = entry.value;
  if (!n.IsSequence() || n.size() != 3)
    return Error(entry.key_node, path, "must be a list of 3 numbers [x, y, z]");
  for (size_t i = 0; i < 3; ++i) {
    const YAML::Node e = n[i];
    CTAB_RETURN_IF_ERROR(ReadDouble(e, Index(path, i), &(*out)[i]));
    if (elems != nullptr) (*elems)[i] = e;
  }
  return Status::Ok();
}

Status Parser::ReadGeometry(const YAML::Node& n, const std::string& path, DeltaGeometry* g) const {
  MapView m;
  CTAB_RETURN_IF_ERROR(ReadMap(n, path, "robots[].geometry", &m));
  struct Field {
    const char* key;
    double* out;
  };
  const Field fields[] = {{"base_radius", &g->base_radius},
                          {"upper_arm", &g->upper_arm},
                          {"lower_arm", &g->lower_arm},
                          {"plate_radius", &g->plate_radius},
                          {"lower_arm_width", &g->lower_arm_width},
                          {"rod_radius", &g->rod_radius}};
  for (const Field& f : fields)
    CTAB_RETURN_IF_ERROR(ReadPositive(m.Find(f.key)->value, Join(path, f.key), f.out));
  if (!(g->lower_arm > g->upper_arm))
    return Error(m.Find("lower_arm")->value, Join(path, "lower_arm"),
                 "must be > upper_arm (" + Fmt(g->upper_arm) + ")");
  if (!(g->rod_radius < g->lower_arm_width / 2))
    return Error(m.Find("rod_radius")->value, Join(path, "rod_radius"),
                 "must be < lower_arm_width / 2 (" + Fmt(g->lower_arm_width / 2) +
                     "): the two rods would overlap");
  return Status::Ok();
}

Status Parser::ReadTools(const Entry& entry, const std::string& path,
                         std::vector<ToolBox>* tools) const {
  const YAML::Node& n = entry.value;
  if (!n.IsSequence())
    return Error(entry.key_node, path, "must be a list of {center, half_extents} boxes");
  if (n.size() > static_cast<size_t>(kMaxConfigTools))
    return Error(entry.key_node, path,
                 "at most " + std::to_string(kMaxConfigTools) + " tools per robot, got " +
                     std::to_string(n.size()));
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string p = Index(path, i);
    MapView m;
    CTAB_RETURN_IF_ERROR(ReadMap(n[i], p, "robots[].tools[]", &m));
    ToolBox tool;
    CTAB_RETURN_IF_ERROR(ReadVec3(*m.Find("center"), Join(p, "center"), &tool.center, nullptr));
    std::array<YAML::Node, 3> elems;
    const std::string hp = Join(p, "half_extents");
    CTAB_RETURN_IF_ERROR(ReadVec3(*m.Find("half_extents"), hp, &tool.half_extents, &elems));
    for (size_t k = 0; k < 3; ++k)
      if (!(tool.half_extents[k] > 0.0))
        return Error(elems[k], Index(hp, k), "must be > 0, got " + Quote(elems[k].Scalar()));
    tools->push_back(tool);
  }
  return Status::Ok();
}

Status Parser::ReadMount(const YAML::Node& n, const std::string& path, Mount* mount) const {
  MapView m;
  CTAB_RETURN_IF_ERROR(ReadMap(n, path, "robots[].mount", &m));
  CTAB_RETURN_IF_ERROR(
      ReadVec3(*m.Find("position"), Join(path, "position"), &mount->position, nullptr));
  const Entry* deg = m.Find("yaw_deg");
  const Entry* rad = m.Find("yaw");
  if (deg != nullptr && rad != nullptr)
    return Error(rad->key_node, Join(path, "yaw"),
                 "give either yaw_deg (degrees) or yaw (radians), not both");
  mount->yaw = 0.0;
  if (deg != nullptr) {
    double d = 0;
    CTAB_RETURN_IF_ERROR(ReadDouble(deg->value, Join(path, "yaw_deg"), &d));
    mount->yaw = d * (kPi / 180.0);
  } else if (rad != nullptr) {
    CTAB_RETURN_IF_ERROR(ReadDouble(rad->value, Join(path, "yaw"), &mount->yaw));
  }
  return Status::Ok();
}

Status Parser::ReadWorkspace(const YAML::Node& n, const std::string& path, WorkspaceBox* ws) const {
  MapView m;
  CTAB_RETURN_IF_ERROR(ReadMap(n, path, "robots[].workspace", &m));
  std::array<YAML::Node, 3> max_elems;
  CTAB_RETURN_IF_ERROR(ReadVec3(*m.Find("min"), Join(path, "min"), &ws->min, nullptr));
  CTAB_RETURN_IF_ERROR(ReadVec3(*m.Find("max"), Join(path, "max"), &ws->max, &max_elems));
  for (size_t k = 0; k < 3; ++k) {
    if (!(ws->min[k] < ws->max[k]))
      return Error(max_elems[k], Index(Join(path, "max"), k),
                   "must be > min[" + std::to_string(k) + "] (" + Fmt(ws->min[k]) + "), got " +
                       Fmt(ws->max[k]));
  }
  return Status::Ok();
}

Status Parser::ReadRobot(const YAML::Node& n, const std::string& path, RobotConfig* robot,
                         YAML::Node* workspace_node) const {
  MapView m;
  CTAB_RETURN_IF_ERROR(ReadMap(n, path, "robots[]", &m));
  CTAB_RETURN_IF_ERROR(ReadName(m.Find("name")->value, Join(path, "name"), &robot->name));
  const YAML::Node kind = m.Find("kind")->value;
  CTAB_RETURN_IF_ERROR(ReadScalarText(kind, Join(path, "kind"), "a robot kind", &robot->kind));
  if (robot->kind != "delta3")
    return Error(kind, Join(path, "kind"),
                 "unknown robot kind " + Quote(robot->kind) + " (supported: delta3)");
  CTAB_RETURN_IF_ERROR(
      ReadGeometry(m.Find("geometry")->value, Join(path, "geometry"), &robot->geometry));
  if (const Entry* tools = m.Find("tools"); tools != nullptr && !tools->value.IsNull())
    CTAB_RETURN_IF_ERROR(ReadTools(*tools, Join(path, "tools"), &robot->tools));
  CTAB_RETURN_IF_ERROR(ReadMount(m.Find("mount")->value, Join(path, "mount"), &robot->mount));
  // Reachability errors point at the `workspace:` key: the box as a whole.
  *workspace_node = m.Find("workspace")->key_node;
  CTAB_RETURN_IF_ERROR(
      ReadWorkspace(m.Find("workspace")->value, Join(path, "workspace"), &robot->workspace));
  return Status::Ok();
}

Status Parser::ReadGrid(const YAML::Node& n, const std::string& path,
                        std::array<uint32_t, 3>* grid) const {
  MapView m;
  CTAB_RETURN_IF_ERROR(ReadMap(n, path, "grid", &m));
  const YAML::Node cells = m.Find("cells")->value;
  const std::string cp = Join(path, "cells");
  if (!cells.IsSequence() || cells.size() != 3)
    return Error(m.Find("cells")->key_node, cp, "must be a list of 3 cell counts [nx, ny, nz]");
  for (size_t k = 0; k < 3; ++k) {
    const YAML::Node e = cells[k];
    uint64_t v = 0;
    CTAB_RETURN_IF_ERROR(ReadUint(e, Index(cp, k), UINT32_MAX, &v));
    const bool pow2 = v != 0 && (v & (v - 1)) == 0;
    if (!pow2 || v < kMinGridCells || v > kMaxGridCells)
      return Error(e, Index(cp, k),
                   "must be a power of two in " + std::to_string(kMinGridCells) + ".." +
                       std::to_string(kMaxGridCells) + ", got " + std::to_string(v));
    (*grid)[k] = static_cast<uint32_t>(v);
  }
  return Status::Ok();
}

Status Parser::ReadTable(const YAML::Node& n, const std::string& path, TableOptions* table) const {
  MapView m;
  CTAB_RETURN_IF_ERROR(ReadMap(n, path, "table", &m));
  if (const Entry* e = m.Find("layout")) {
    std::string text;
    CTAB_RETURN_IF_ERROR(ReadScalarText(e->value, Join(path, "layout"), "6d, 5d or 4d", &text));
    Result<Layout> l = ParseLayout(text);
    if (!l.ok()) return Error(e->value, Join(path, "layout"), l.status().message());
    table->layout = *l;
  }
  if (const Entry* e = m.Find("threshold")) {
    uint64_t t = 0;
    CTAB_RETURN_IF_ERROR(ReadUint(e->value, Join(path, "threshold"), UINT32_MAX, &t));
    table->threshold = static_cast<uint32_t>(t);
  }
  if (const Entry* e = m.Find("symmetry")) {
    std::string text;
    CTAB_RETURN_IF_ERROR(ReadScalarText(e->value, Join(path, "symmetry"), "auto or off", &text));
    if (text == "auto") {
      table->symmetry = SymmetryMode::kAuto;
    } else if (text == "off") {
      table->symmetry = SymmetryMode::kOff;
    } else {
      return Error(e->value, Join(path, "symmetry"), "must be auto or off, got " + Quote(text));
    }
  }
  table->split.clear();
  if (const Entry* e = m.Find("split")) {
    const std::string sp = Join(path, "split");
    if (e->value.IsSequence()) {
      for (size_t i = 0; i < e->value.size(); ++i) {
        std::string text;
        const YAML::Node item = e->value[i];
        CTAB_RETURN_IF_ERROR(ReadScalarText(item, Index(sp, i), "an axis name", &text));
        Result<std::vector<int>> one = ParseSplitAxes(text);
        if (!one.ok() || one->size() != 1)
          return Error(item, Index(sp, i),
                       "must be one axis name (x, y, z, x', y', z'), got " + Quote(text));
        table->split.push_back((*one)[0]);
      }
    } else {
      std::string text;
      CTAB_RETURN_IF_ERROR(ReadScalarText(e->value, sp, "a list of axis names", &text));
      Result<std::vector<int>> axes = ParseSplitAxes(text);
      if (!axes.ok()) return Error(e->value, sp, axes.status().message());
      table->split = *axes;
    }
    const size_t want = 6 - static_cast<size_t>(LayoutDims(table->layout));
    if (table->split.size() != want) {
      std::string l = std::to_string(LayoutDims(table->layout)) + "d";
      return Error(e->value, sp,
                   "layout " + l + " splits " + std::to_string(want) + " axis/axes, got " +
                       std::to_string(table->split.size()));
    }
    if (want == 2 && table->split[0] == table->split[1])
      return Error(e->value, sp, "the two split axes must differ");
  }
  return Status::Ok();
}

Status Parser::ReadPairs(const Entry& entry, const std::string& path, CellConfig* c) const {
  const YAML::Node& n = entry.value;
  if (n.IsScalar()) {
    if (n.Scalar() == "auto") {
      c->pairs_auto = true;
      return Status::Ok();
    }
    return Error(n, path, "must be auto or a list of [name, name] pairs, got " + Quote(n.Scalar()));
  }
  if (!n.IsSequence() || n.size() == 0)
    return Error(entry.key_node, path, "must be auto or a non-empty list of [name, name] pairs");
  c->pairs_auto = false;
  c->pairs.clear();
  std::vector<int> first_line;  // line of each stored pair, for duplicate messages
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string p = Index(path, i);
    const YAML::Node pair = n[i];
    if (!pair.IsSequence() || pair.size() != 2)
      return Error(pair, p, "must be a pair [name, name]");
    int idx[2];
    for (size_t k = 0; k < 2; ++k) {
      std::string name;
      const YAML::Node e = pair[k];
      CTAB_RETURN_IF_ERROR(ReadScalarText(e, Index(p, k), "a robot name", &name));
      idx[k] = -1;
      for (size_t r = 0; r < c->robots.size(); ++r)
        if (c->robots[r].name == name) idx[k] = static_cast<int>(r);
      if (idx[k] < 0) return Error(e, Index(p, k), "no robot named " + Quote(name));
    }
    if (idx[0] == idx[1]) return Error(pair, p, "a pair needs two different robots");
    std::pair<int, int> pr(std::min(idx[0], idx[1]), std::max(idx[0], idx[1]));
    for (size_t j = 0; j < c->pairs.size(); ++j)
      if (c->pairs[j] == pr)
        return Error(pair, p,
                     "duplicate pair " + c->robots[pr.first].name + "-" +
                         c->robots[pr.second].name + " (also at line " +
                         std::to_string(first_line[j]) + ")");
    c->pairs.push_back(pr);
    first_line.push_back(LineOf(pair));
  }
  std::sort(c->pairs.begin(), c->pairs.end());
  return Status::Ok();
}

std::string PointText(const std::array<double, 3>& p) {
  return "(" + Fmt(p[0]) + ", " + Fmt(p[1]) + ", " + Fmt(p[2]) + ")";
}

Status Parser::CheckReachable(const RobotConfig& robot, const std::array<uint32_t, 3>& grid,
                              const YAML::Node& workspace_node, const std::string& path) const {
  const WorkspaceBox& ws = robot.workspace;
  auto fail = [&](const std::array<double, 3>& p, const DeltaReach& r, const std::string& what) {
    return Error(
        workspace_node, path,
        what + PointText(p) + " is not reachable (arm " + std::to_string(r.arm) + ": |K| > rho)");
  };
  // The eight box corners first: the most likely to fail, and the clearest message.
  for (int k = 0; k < 8; ++k) {
    std::array<double, 3> p;
    for (int a = 0; a < 3; ++a) p[a] = (k >> a & 1) ? ws.max[a] : ws.min[a];
    DeltaReach r = DeltaReachMargin(robot.geometry, p);
    if (!r.reachable) return fail(p, r, "point ");
  }
  for (int a = 0; a < 3; ++a) {
    if (!((ws.max[a] - ws.min[a]) / grid[a] >= kMinCellSize))
      return Error(workspace_node, path,
                   "cells along axis " + std::to_string(a) + " would be smaller than 1 um");
  }
  // Every grid-cell corner, computed by common/grid.h's AxisGrid as the
  // builder will: lower(j) for every cell and upper(n - 1), plus max itself
  // should upper(n - 1) round differently.
  std::array<std::vector<double>, 3> ticks;
  for (int a = 0; a < 3; ++a) {
    const AxisGrid axis(ws.min[a], ws.max[a], grid[a]);
    for (uint32_t j = 0; j < grid[a]; ++j) ticks[a].push_back(axis.lower(j));
    ticks[a].push_back(axis.upper(grid[a] - 1));
    if (ticks[a].back() != ws.max[a]) ticks[a].push_back(ws.max[a]);
  }
  for (double z : ticks[2])
    for (double y : ticks[1])
      for (double x : ticks[0]) {
        std::array<double, 3> p{x, y, z};
        DeltaReach r = DeltaReachMargin(robot.geometry, p);
        if (!r.reachable) return fail(p, r, "grid point ");
      }
  // Then every point in between: the reachable set is not convex (the zone
  // too close to the base is a convex hole that can poke into a cell between
  // its corners), so corners alone prove nothing about a cell's interior.
  BoxReach box =
      ProveBoxReachable(robot.geometry, ws.min, ws.max, kReachProofMinEdge, kReachProofMaxBoxes);
  if (box.outcome == BoxReach::Outcome::kUnreachable) {
    DeltaReach r = DeltaReachMargin(robot.geometry, box.point);
    return fail(box.point, r, "interior point ");
  }
  if (box.outcome == BoxReach::Outcome::kUndecided) {
    char margin[32];
    std::snprintf(margin, sizeof(margin), "%.1e", box.margin);
    return Error(workspace_node, path,
                 "cannot prove every point reachable: near " + PointText(box.point) +
                     " the box grazes the reach limit (arm " + std::to_string(box.arm) +
                     ", margin " + margin + " m); keep the workspace clear of it");
  }
  return Status::Ok();
}

// The documents of a YAML text, as far as the start of their first node:
// where it is and whether the document is nothing but a null. Fed by
// YAML::Parser::HandleNextDocument.
class DocumentScan : public YAML::EventHandler {
 public:
  struct Doc {
    YAML::Mark mark = YAML::Mark::null_mark();
    bool lone_null = true;
  };
  std::vector<Doc> docs;

  void OnDocumentStart(const YAML::Mark&) override {
    docs.emplace_back();
    first_ = true;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { Node(m, true); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { Node(m, false); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    Node(m, false);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Node(m, false);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Node(m, false);
  }
  void OnMapEnd() override {}

 private:
  void Node(const YAML::Mark& m, bool null) {
    if (docs.empty()) return;
    if (first_) {
      docs.back().mark = m;
      docs.back().lone_null = null;
      first_ = false;
    } else {
      docs.back().lone_null = false;
    }
  }
  bool first_ = false;
};

Result<CellConfig> Parser::Parse(const std::string& text) {
  std::vector<YAML::Node> docs;
  try {
    // Not YAML::LoadAll: in yaml-cpp 0.7 it never ends on some malformed
    // input (a ',' where a node should start: the parser reports an empty
    // document without consuming the token, again and again, each one
    // kept in memory). So at most three documents are scanned first; two
    // empty ones in a row at the same place are that stuck parser, a syntax
    // error. A single document is then loaded (YAML::Load parses one).
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentScan scan;
    for (int i = 0; i < 3 && parser.HandleNextDocument(scan); ++i) {
    }
    for (size_t i = 1; i < scan.docs.size(); ++i) {
      const DocumentScan::Doc &a = scan.docs[i - 1], &b = scan.docs[i];
      if (a.lone_null && b.lone_null && a.mark.pos == b.mark.pos) {
        return Error(b.mark.is_null() ? 1 : b.mark.line + 1, "",
                     "YAML syntax error: no node can start here");
      }
    }
    if (scan.docs.size() > 1) {
      const YAML::Mark& m = scan.docs[1].mark;
      return Error(m.is_null() ? 1 : m.line + 1, "", "more than one YAML document");
    }
    if (!scan.docs.empty()) docs.push_back(YAML::Load(text));
  } catch (const YAML::DeepRecursion& e) {
    int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    return Error(line, "", "YAML nested too deeply");
  } catch (const YAML::Exception& e) {
    int line = e.mark.is_null() ? 1 : e.mark.line + 1;
    return Error(line, "", "YAML syntax error: " + e.msg);
  } catch (const std::exception& e) {
    return Error(1, "", std::string("YAML error: ") + e.what());
  }
  if (docs.empty()) return Error(1, "", "empty config");
  if (docs.size() > 1) return Error(LineOf(docs[1]), "", "more than one YAML document");
  const YAML::Node root = docs[0];

  CellConfig c;
  c.source = source_;
  MapView top;
  CTAB_RETURN_IF_ERROR(ReadMap(root, "", "", &top));
  CTAB_RETURN_IF_ERROR(ReadName(top.Find("cell")->value, "cell", &c.cell));

  const YAML::Node robots = top.Find("robots")->value;
  const YAML::Node robots_key = top.Find("robots")->key_node;
  if (!robots.IsSequence()) return Error(robots_key, "robots", "must be a list of robots");
  std::vector<YAML::Node> workspace_nodes;
  for (size_t i = 0; i < robots.size(); ++i) {
    RobotConfig robot;
    YAML::Node ws;
    const std::string p = Index("robots", i);
    CTAB_RETURN_IF_ERROR(ReadRobot(robots[i], p, &robot, &ws));
    for (size_t j = 0; j < c.robots.size(); ++j)
      if (c.robots[j].name == robot.name)
        return Error(robots[i]["name"], Join(p, "name"),
                     "duplicate robot name " + Quote(robot.name) + " (also robots[" +
                         std::to_string(j) + "])");
    c.robots.push_back(std::move(robot));
    workspace_nodes.push_back(ws);
  }
  if (c.robots.size() < 2)
    return Error(robots_key, "robots",
                 "a cell needs at least 2 robots, got " + std::to_string(c.robots.size()));

  CTAB_RETURN_IF_ERROR(ReadGrid(top.Find("grid")->value, "grid", &c.grid));
  if (const Entry* t = top.Find("table"); t != nullptr && !t->value.IsNull())
    CTAB_RETURN_IF_ERROR(ReadTable(t->value, "table", &c.table));
  if (const Entry* p = top.Find("pairs")) CTAB_RETURN_IF_ERROR(ReadPairs(*p, "pairs", &c));

  for (size_t i = 0; i < c.robots.size(); ++i)
    CTAB_RETURN_IF_ERROR(CheckReachable(c.robots[i], c.grid, workspace_nodes[i],
                                        Join(Index("robots", i), "workspace")));
  return c;
}

}  // namespace

Result<CellConfig> ParseCellConfig(const std::string& yaml_text, const std::string& source) {
  // yaml-cpp may throw from node access too (it should not for the checked
  // accesses above); nothing may escape a library API.
  try {
    Parser parser(source);
    return parser.Parse(yaml_text);
  } catch (const std::exception& e) {
    return Status::InvalidArgument(source + ":1: (document): cannot read config: " + e.what());
  } catch (...) {
    return Status::InvalidArgument(source + ":1: (document): cannot read config");
  }
}

Result<CellConfig> LoadCellConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::IoError(path + ": read failed");
  return ParseCellConfig(text.str(), path);
}

}  // namespace ctab
