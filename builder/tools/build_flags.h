// Command-line parsing shared by the build commands (build, shard, and any
// command that builds a table): the table-layout overrides
// (--layout, --split, --threshold, --symmetry) and checked integer values.
#ifndef CTAB_BUILDER_TOOLS_BUILD_FLAGS_H_
#define CTAB_BUILDER_TOOLS_BUILD_FLAGS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/status.h"

namespace ctab {

// Limits of the integer flags shared by the build commands. Shards: 2^20
// is far beyond any useful split (a pair has about 4096 blocks) and keeps
// K/S within 32 bits. Threads: beyond any machine we target.
inline constexpr int64_t kMaxShards = int64_t{1} << 20;
inline constexpr int64_t kMaxThreads = 4096;

// Flags given on the command line; unset ones leave the config's value.
struct TableFlags {
  std::optional<Layout> layout;
  std::optional<std::vector<int>> split;
  std::optional<uint32_t> threshold;
  std::optional<SymmetryMode> symmetry;
};

// Help text for the four flags, one per line, indented by two spaces.
extern const char kTableFlagsHelp[];

// Walks a command line: argv[*i] is a flag; Value() takes its value from
// "--flag=value" or from the next argument.
class FlagCursor {
 public:
  FlagCursor(int argc, char** argv) : argc_(argc), argv_(argv) {}
  bool Done() const { return i_ >= argc_; }
  // The current argument without any "=value" part; advances past it.
  std::string Next();
  // The value of the flag Next() returned, or an error naming the flag.
  Result<std::string> Value();
  Result<int64_t> IntValue(int64_t min, int64_t max);
  // The same into *out; a bad or missing value goes to *error instead.
  void StringInto(std::string* out, Status* error);
  template <typename T>
  void IntInto(int64_t min, int64_t max, T* out, Status* error) {
    Result<int64_t> v = IntValue(min, max);
    if (v.ok()) {
      *out = static_cast<T>(v.value());
    } else {
      *error = v.status();
    }
  }

 private:
  int argc_;
  char** argv_;
  int i_ = 1;  // argv[0] is the command name
  std::string flag_;
  std::optional<std::string> inline_value_;
};

// If `flag` is one of the table flags, reads its value into `flags` and
// returns true (an invalid value is an error); otherwise false.
Result<bool> ConsumeTableFlag(const std::string& flag, FlagCursor* cursor, TableFlags* flags);

// `--cells three|two` (build, batch): true if `flag` is --cells, with
// *three_valued set from its value or *error set.
bool ConsumeCellsFlag(const std::string& flag, FlagCursor* cursor, bool* three_valued,
                      Status* error);
// Its help line, for usage texts.
extern const char kCellsFlagHelp[];

// The config's table options with the flags applied, checked: the split
// axes must number 6 - dims for the layout (when a flag changes the layout
// but not the split, a config split of the wrong count falls back to the
// new layout's default).
Result<TableOptions> ApplyTableFlags(const TableOptions& config_table, const TableFlags& flags);

// Flags that reproduce `table` exactly (what a worker process is given).
std::vector<std::string> TableOptionsToArgs(const TableOptions& table);

// The build time recorded in a table: $SOURCE_DATE_EPOCH when set (the
// reproducible-builds convention, so that two builds can be compared byte
// for byte), else now. Errors: a malformed SOURCE_DATE_EPOCH.
Result<int64_t> BuildTimeUnix();

// Parses an integer with every character checked (no atoi).
Result<int64_t> ParseInt(const std::string& text, int64_t min, int64_t max,
                         const std::string& what);

}  // namespace ctab

#endif  // CTAB_BUILDER_TOOLS_BUILD_FLAGS_H_
