// MpiBatchBuilder and ServeMpiBatch (batch_mpi.h).
#include "builder/batch/batch_mpi.h"

#include <algorithm>
#include <charconv>
#include <optional>
#include <string>
#include <utility>

#include "builder/config/cell_config.h"
#include "builder/distribute/local_build.h"
#include "builder/distribute/mpi_build.h"

namespace ctab {
namespace {

struct TableMessage {
  uint32_t shards = 0;
  int threads = 0;
  std::string config_yaml;
};

std::string Encode(const TableMessage& m) {
  return std::to_string(m.shards) + " " + std::to_string(m.threads) + "\n" + m.config_yaml;
}

Result<TableMessage> Decode(const std::string& text) {
  TableMessage m;
  const size_t eol = text.find('\n');
  const size_t space = text.find(' ');
  const char* begin = text.data();
  if (eol == std::string::npos || space == std::string::npos || space > eol ||
      std::from_chars(begin, begin + space, m.shards).ec != std::errc() ||
      std::from_chars(begin + space + 1, begin + eol, m.threads).ec != std::errc() ||
      m.shards == 0) {
    return Status::Corrupt("MPI batch: malformed table message from rank 0");
  }
  m.config_yaml = text.substr(eol + 1);
  return m;
}

// The options every rank builds with: those of the config itself (what
// RunBatch resolves too) and rank 0's threads, so that the ranks agree.
BuildOptions OptionsOf(const CellConfig& config, int threads) {
  BuildOptions options;
  options.table = config.table;
  options.threads = threads;
  return options;
}

}  // namespace

Result<TableContent> MpiBatchBuilder::Build(const ManifestTable& entry, const BuildOptions& options,
                                            ProgressSink* progress) {
  TableMessage m;
  m.shards =
      shards_ > 0 ? shards_ : kShardsPerWorker * static_cast<uint32_t>(std::max(1, MpiSize() - 1));
  m.threads = options.threads;
  m.config_yaml = entry.resolved_yaml;
  // Rank 0 builds from the text the others parse, so every rank holds the
  // same config by construction.
  Result<CellConfig> config = ParseCellConfig(m.config_yaml, entry.where);
  if (!config.ok()) return config.status();  // before the broadcast: still in step
  if (Result<std::string> sent = MpiBroadcast(Encode(m)); !sent.ok()) {
    in_step_ = false;
    return sent.status();
  }
  Result<std::optional<TableContent>> table =
      MpiBuildTable(config.value(), OptionsOf(config.value(), m.threads), m.shards, progress);
  if (!table.ok()) {
    const StatusCode code = table.status().code();
    // mpi_build.h: only these return with workers still waiting.
    if (code == StatusCode::kCancelled || code == StatusCode::kIoError) in_step_ = false;
    return table.status();
  }
  return std::move(table.value().value());
}

Status MpiBatchBuilder::Finish() {
  Result<std::string> sent = MpiBroadcast(std::string());
  if (!sent.ok()) in_step_ = false;
  return sent.status();
}

Status ServeMpiBatch() {
  for (;;) {
    Result<std::string> text = MpiBroadcast(std::string());
    if (!text.ok()) return text.status();
    if (text->empty()) return Status::Ok();
    Result<TableMessage> m = Decode(text.value());
    if (!m.ok()) return m.status();
    Result<CellConfig> config = ParseCellConfig(m->config_yaml, "table config from rank 0");
    if (!config.ok()) return config.status();
    Result<std::optional<TableContent>> done =
        MpiBuildTable(config.value(), OptionsOf(config.value(), m->threads), m->shards, nullptr);
    if (!done.ok()) return done.status();
  }
}

}  // namespace ctab
