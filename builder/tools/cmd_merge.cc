// ctab-build merge: turns a complete set of shard files into the table.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "builder/config/cell_config.h"
#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "builder/shard/shard_file.h"
#include "common/format/table_writer.h"
#include "builder/tools/build_flags.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"
#include "common/model/cell.h"

namespace ctab {
namespace {

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot open shard file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Status::IoError(path + ": read failed");
  return bytes;
}

// The layout flags given to merge must describe the shards: they cannot
// change a layout that was sampled already. (MergeShards checks that the
// shards agree with each other; the first one stands for all.)
Status CheckFlagsMatchShards(const TableFlags& flags, const std::string& first_shard,
                             const std::string& name) {
  Result<ShardFile> shard = ParseShard(first_shard, name);
  if (!shard.ok()) return shard.status();
  auto mismatch = [&](const std::string& flag, const std::string& built) {
    return Status::Mismatch(flag + " does not match the shards: " + name + " was built with " +
                            built);
  };
  if (flags.layout && *flags.layout != shard->layout) {
    return mismatch("--layout", "layout " + std::to_string(LayoutDims(shard->layout)) + "d");
  }
  if (flags.split && *flags.split != shard->split) {
    return mismatch("--split", "split " + SplitAxesName(shard->split));
  }
  if (flags.threshold && *flags.threshold != shard->threshold) {
    return mismatch("--threshold", "threshold " + std::to_string(shard->threshold));
  }
  if (flags.symmetry && *flags.symmetry != shard->symmetry) {
    return mismatch("--symmetry", std::string("symmetry ") +
                                      (shard->symmetry == SymmetryMode::kOff ? "off" : "auto"));
  }
  return Status::Ok();
}

}  // namespace

int RunMerge(int argc, char** argv) {
  std::vector<std::string> inputs;
  std::string output;
  std::string config_path;
  bool three_valued = true;
  TableFlags table_flags;
  bool quiet = false;  // accepted for symmetry with build: merge prints only errors
  auto app = cli::MakeApp(
      "ctab-build merge",
      "Merges the shard files of one build (from `ctab-build shard`, in any order)\n"
      "into the table, written atomically. Refuses a missing, duplicate, foreign\n"
      "(other config or options) or corrupt shard.");
  app->add_option("FILE", inputs, "the shard files")->required();
  cli::AddOutput(*app, &output, "TABLE", "the table file to write (atomically)")->required();
  app->add_option("--config", config_path,
                  "the config the shards were built from (its hash is checked): the table is "
                  "then three-valued, as `build` makes it; without it, two-valued")
      ->type_name("CONFIG");
  CLI::Option* cells = AddCells(*app, &three_valued);
  cells->description(cells->get_description() + "; three needs --config");
  AddTableFlags(*app, &table_flags);
  cli::AddQuiet(*app, &quiet)
      ->description("accepted for symmetry with build: merge prints only errors");
  app->footer(
      "The layout flags do not change the table: the shards fix the layout; given flags\n"
      "are checked against what the shards were built with.\n"
      "The table records the build time: $SOURCE_DATE_EPOCH if set, else now.");
  app->callback([&] {
    if (cells->count() > 0 && three_valued && config_path.empty()) {
      throw CLI::ValidationError("--cells", "three needs --config CONFIG (the exact model)");
    }
  });
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;

  std::vector<std::string> files;
  for (const std::string& path : inputs) {
    Result<std::string> bytes = ReadFile(path);
    if (!bytes.ok()) {
      std::fprintf(stderr, "ctab-build merge: %s\n", bytes.status().ToString().c_str());
      return 1;
    }
    files.push_back(std::move(bytes).value());
  }
  // Checked before the merge consumes the files (it frees each file's bytes
  // once parsed), reported after the merge's own errors.
  const Status flags_ok = CheckFlagsMatchShards(table_flags, files.front(), inputs.front());
  Result<TableContent> table = MergeShards(std::move(files), inputs);
  if (table.ok() && !flags_ok.ok()) table = flags_ok;
  if (!table.ok()) {
    std::fprintf(stderr, "ctab-build merge: %s\n", table.status().ToString().c_str());
    return 1;
  }
  Result<int64_t> when = BuildTimeUnix();
  if (!when.ok()) {
    std::fprintf(stderr, "ctab-build merge: %s\n", when.status().ToString().c_str());
    return 1;
  }
  if (!config_path.empty() && three_valued) {
    Result<CellConfig> config = LoadCellConfig(config_path);
    Status made = config.ok() ? Status::Ok() : config.status();
    if (made.ok() && ConfigHash(config.value()) != table->config_hash) {
      made = Status::Mismatch(config_path + ": not the config the shards were built from");
    }
    if (made.ok()) made = MakeThreeValued(config.value(), 0, &table.value());
    if (!made.ok()) {
      std::fprintf(stderr, "ctab-build merge: %s\n", made.ToString().c_str());
      return 1;
    }
  }
  table->build_time_unix = when.value();
  Status written = WriteTable(table.value(), output);
  if (!written.ok()) {
    std::fprintf(stderr, "ctab-build merge: %s\n", written.ToString().c_str());
    return 1;
  }
  return 0;
}

}  // namespace ctab
