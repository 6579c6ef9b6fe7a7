#include "builder/tools/build_flags.h"

#include <cstdlib>
#include <ctime>

namespace ctab {
namespace {

// A check from one of the config's parsers: the parser's message names
// what is wrong with the value; CLI11 puts the option's name before it.
template <typename T>
CLI::Validator ParsedBy(Result<T> (*parse)(const std::string&), const std::string& what) {
  return CLI::Validator(
      [parse](std::string& input) -> std::string {
        Result<T> r = parse(input);
        return r.ok() ? std::string() : r.status().message();
      },
      what);
}

}  // namespace

void AddTableFlags(CLI::App& app, TableFlags* flags) {
  app.add_option_function<std::string>(
         "--layout", [flags](const std::string& v) { flags->layout = ParseLayout(v).value(); },
         "table layout (default: the config's table: section, else 4d)")
      ->check(ParsedBy(&ParseLayout, ""))
      ->type_name("6d|5d|4d");
  app.add_option_function<std::string>(
         "--split", [flags](const std::string& v) { flags->split = ParseSplitAxes(v).value(); },
         "axes split off the quadtree, e.g. \"z,z'\" or \"y,y'\" (4d), \"z'\" (5d)")
      ->check(ParsedBy(&ParseSplitAxes, ""))
      ->type_name("AXES");
  // Thresholds count cells of a 2D slice: at most 1024 x 1024 of them.
  app.add_option_function<uint32_t>(
         "--threshold", [flags](uint32_t t) { flags->threshold = t; },
         "4d slice clustering threshold in cells (0 = exact slices)")
      ->check(cli::IntRange(0, int64_t{kMaxGridCells} * kMaxGridCells))
      ->type_name("T");
  app.add_option_function<std::string>(
         "--symmetry",
         [flags](const std::string& v) {
           flags->symmetry = v == "off" ? SymmetryMode::kOff : SymmetryMode::kAuto;
         },
         "fold the mirror symmetry when it is sound, or never")
      ->check(CLI::IsMember({"auto", "off"}).description(""))
      ->type_name("auto|off");
}

CLI::Option* AddCells(CLI::App& app, bool* three_valued) {
  return app
      .add_option_function<std::string>(
          "--cells", [three_valued](const std::string& v) { *three_valued = v != "two"; },
          "three (default): cells free, colliding or boundary, boundary cells answered by the "
          "exact model the table carries (format 3); two: free or not free, conservative "
          "(format 2)")
      ->check(CLI::IsMember({"three", "two"}).description(""))
      ->type_name("three|two");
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
  const std::optional<int64_t> v = cli::ParseDecimal(epoch, 0, INT64_MAX);
  if (!v) {
    return Status::InvalidArgument(std::string("SOURCE_DATE_EPOCH must be an integer in [0, ") +
                                   std::to_string(INT64_MAX) + "], got '" + epoch + "'");
  }
  return *v;
}

}  // namespace ctab
