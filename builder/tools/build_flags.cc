#include "builder/tools/build_flags.h"

#include <cerrno>
#include <cstdlib>
#include <ctime>

namespace ctab {

const char kTableFlagsHelp[] =
    "  --layout 6d|5d|4d     table layout (default: the config's table: section, else 4d)\n"
    "  --split AXES          axes split off the quadtree, e.g. \"z,z'\" or \"y,y'\" (4d), \"z'\" "
    "(5d)\n"
    "  --threshold T         4d slice clustering threshold in cells (0 = exact slices)\n"
    "  --symmetry auto|off   fold the mirror symmetry when it is sound, or never\n";

std::string FlagCursor::Next() {
  std::string arg = argv_[i_++];
  inline_value_.reset();
  const size_t eq = arg.find('=');
  if (arg.rfind("--", 0) == 0 && eq != std::string::npos) {
    inline_value_ = arg.substr(eq + 1);
    arg.resize(eq);
  }
  flag_ = arg;
  return arg;
}

Result<std::string> FlagCursor::Value() {
  if (inline_value_) {
    std::string v = *inline_value_;
    inline_value_.reset();
    return v;
  }
  if (i_ >= argc_) return Status::InvalidArgument(flag_ + " needs a value");
  return std::string(argv_[i_++]);
}

void FlagCursor::StringInto(std::string* out, Status* error) {
  Result<std::string> v = Value();
  if (v.ok()) {
    *out = v.value();
  } else {
    *error = v.status();
  }
}

Result<int64_t> FlagCursor::IntValue(int64_t min, int64_t max) {
  Result<std::string> v = Value();
  if (!v.ok()) return v.status();
  return ParseInt(v.value(), min, max, flag_);
}

Result<int64_t> ParseInt(const std::string& text, int64_t min, int64_t max,
                         const std::string& what) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < min || v > max) {
    return Status::InvalidArgument(what + " must be an integer in [" + std::to_string(min) + ", " +
                                   std::to_string(max) + "], got '" + text + "'");
  }
  return static_cast<int64_t>(v);
}

const char kCellsFlagHelp[] =
    "  --cells three|two     three (default): cells free, colliding or boundary, boundary\n"
    "                        cells answered by the exact model the table carries (format\n"
    "                        3); two: free or not free, conservative (format 2)\n";

bool ConsumeCellsFlag(const std::string& flag, FlagCursor* cursor, bool* three_valued,
                      Status* error) {
  if (flag != "--cells") return false;
  std::string v;
  cursor->StringInto(&v, error);
  if (error->ok() && v != "three" && v != "two") {
    *error = Status::InvalidArgument("--cells: expected three or two, got '" + v + "'");
  }
  *three_valued = v != "two";
  return true;
}

Result<bool> ConsumeTableFlag(const std::string& flag, FlagCursor* cursor, TableFlags* flags) {
  if (flag != "--layout" && flag != "--split" && flag != "--threshold" && flag != "--symmetry") {
    return false;
  }
  if (flag == "--threshold") {
    // Thresholds count cells of a 2D slice: at most 1024 x 1024 of them.
    Result<int64_t> t = cursor->IntValue(0, int64_t{kMaxGridCells} * kMaxGridCells);
    if (!t.ok()) return t.status();
    flags->threshold = static_cast<uint32_t>(t.value());
    return true;
  }
  Result<std::string> v = cursor->Value();
  if (!v.ok()) return v.status();
  if (flag == "--layout") {
    Result<Layout> l = ParseLayout(v.value());
    if (!l.ok()) return Status::InvalidArgument("--layout: " + l.status().message());
    flags->layout = l.value();
  } else if (flag == "--split") {
    Result<std::vector<int>> s = ParseSplitAxes(v.value());
    if (!s.ok()) return Status::InvalidArgument("--split: " + s.status().message());
    flags->split = s.value();
  } else {
    if (v.value() == "auto") {
      flags->symmetry = SymmetryMode::kAuto;
    } else if (v.value() == "off") {
      flags->symmetry = SymmetryMode::kOff;
    } else {
      return Status::InvalidArgument("--symmetry must be auto or off, got '" + v.value() + "'");
    }
  }
  return true;
}

Result<TableOptions> ApplyTableFlags(const TableOptions& config_table, const TableFlags& flags) {
  TableOptions t = config_table;
  const size_t want_split = [](Layout l) {
    return static_cast<size_t>(6 - LayoutDims(l));
  }(flags.layout.value_or(t.layout));
  if (flags.layout) {
    t.layout = *flags.layout;
    if (!flags.split && !t.split.empty() && t.split.size() != want_split) t.split.clear();
  }
  if (flags.split) t.split = *flags.split;
  if (flags.threshold) t.threshold = *flags.threshold;
  if (flags.symmetry) t.symmetry = *flags.symmetry;
  if (!t.split.empty() && t.split.size() != want_split) {
    return Status::InvalidArgument("--split '" + SplitAxesName(t.split) + "' names " +
                                   std::to_string(t.split.size()) + " axes, but layout " +
                                   std::to_string(LayoutDims(t.layout)) + "d splits off " +
                                   std::to_string(want_split));
  }
  return t;
}

std::vector<std::string> TableOptionsToArgs(const TableOptions& table) {
  std::vector<std::string> args = {
      "--layout",    std::to_string(LayoutDims(table.layout)) + "d",
      "--threshold", std::to_string(table.threshold),
      "--symmetry",  table.symmetry == SymmetryMode::kOff ? "off" : "auto"};
  if (!table.split.empty()) {
    args.push_back("--split");
    args.push_back(SplitAxesName(table.split));
  }
  return args;
}

Result<int64_t> BuildTimeUnix() {
  const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
  if (epoch == nullptr || *epoch == '\0') return static_cast<int64_t>(std::time(nullptr));
  return ParseInt(epoch, 0, INT64_MAX, "SOURCE_DATE_EPOCH");
}

}  // namespace ctab
