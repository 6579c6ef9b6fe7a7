#include "builder/config/config_keys.h"

#include <algorithm>
#include <vector>

#include "builder/config/cell_config.h"

namespace ctab {
namespace {

constexpr KeyRule kTopKeys[] = {
    {"cell", true}, {"robots", true}, {"grid", true}, {"table", false}, {"pairs", false}};
constexpr KeyRule kRobotKeys[] = {{"name", true},   {"kind", true},  {"geometry", true},
                                  {"tools", false}, {"mount", true}, {"workspace", true}};
constexpr KeyRule kGeometryKeys[] = {{"base_radius", true},     {"upper_arm", true},
                                     {"lower_arm", true},       {"plate_radius", true},
                                     {"lower_arm_width", true}, {"rod_radius", true}};
constexpr KeyRule kToolKeys[] = {{"center", true}, {"half_extents", true}};
constexpr KeyRule kMountKeys[] = {{"position", true}, {"yaw_deg", false}, {"yaw", false}};
constexpr KeyRule kWorkspaceKeys[] = {{"min", true}, {"max", true}};
constexpr KeyRule kGridKeys[] = {{"cells", true}};
constexpr KeyRule kTableKeys[] = {
    {"layout", false}, {"threshold", false}, {"symmetry", false}, {"split", false}};

template <size_t N>
constexpr KeyTable Table(const char* prefix, const KeyRule (&rules)[N]) {
  return {prefix, rules, N};
}

const KeyTable kTables[] = {
    Table("", kTopKeys),
    Table("robots[]", kRobotKeys),
    Table("robots[].geometry", kGeometryKeys),
    Table("robots[].tools[]", kToolKeys),
    Table("robots[].mount", kMountKeys),
    Table("robots[].workspace", kWorkspaceKeys),
    Table("grid", kGridKeys),
    Table("table", kTableKeys),
};

// Edit distance, for "did you mean" hints on misspelt keys.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

const char* NearestKey(const std::string& name, const KeyTable& table) {
  const char* best = nullptr;
  size_t best_d = 3;
  for (size_t i = 0; i < table.count; ++i) {
    size_t d = EditDistance(name, table.rules[i].name);
    if (d < best_d && 2 * d < name.size()) best = table.rules[i].name, best_d = d;
  }
  return best;
}

const KeyTable* FindKeyTable(const std::string& prefix) {
  for (const KeyTable& t : kTables)
    if (prefix == t.prefix) return &t;
  return nullptr;
}

std::vector<std::string> AcceptedConfigKeys() {
  std::vector<std::string> keys;
  for (const KeyTable& t : kTables)
    for (size_t i = 0; i < t.count; ++i) {
      const std::string prefix = t.prefix;
      keys.push_back(prefix.empty() ? std::string(t.rules[i].name)
                                    : prefix + "." + t.rules[i].name);
    }
  return keys;
}

}  // namespace ctab
