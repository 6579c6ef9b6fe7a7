// TableKey: XXH64 of a fixed little-endian record (table_key.h lists what
// it covers). The options part is the shard files' OptionsFingerprint, the
// one definition of "options that change a table", so the key cannot miss
// an option the builder learns later.
#include "builder/batch/table_key.h"

#include <cstdio>
#include <vector>

#include "builder/sample/pair_space.h"
#include "builder/shard/shard_file.h"
#include "common/format/table_format.h"
#include "common/xxhash64.h"

#ifndef CTAB_VERSION_STRING
#error "CTAB_VERSION_STRING must be defined by the build (CMakeLists.txt)"
#endif

namespace ctab {
namespace {

// Bump when the record below changes: every table is then rebuilt once.
constexpr uint64_t kKeyFormat = 1;

void PutU64(std::vector<unsigned char>* out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<unsigned char>(v >> (8 * i)));
}

}  // namespace

const std::string& BatchBuilderVersion() {
  static const std::string version = std::string("ctab ") + CTAB_VERSION_STRING;
  return version;
}

Result<uint64_t> TableKey(const CellConfig& config, const BuildOptions& options, bool three_valued) {
  const TableOptions& t = options.table;
  Result<std::vector<int>> split = ResolveSplitAxes(t.layout, t.split);
  if (!split.ok()) return split.status();
  std::vector<unsigned char> record;
  for (char c : std::string("ctab-table-key")) record.push_back(static_cast<unsigned char>(c));
  PutU64(&record, kKeyFormat);
  PutU64(&record, ConfigHash(config));
  PutU64(&record, OptionsFingerprint(t.layout, split.value(), t.threshold, t.symmetry,
                                     options.swept, BatchBuilderVersion()));
  PutU64(&record, format::kFormatVersion);
  PutU64(&record, three_valued ? 3 : 2);  // cell states per table
  return Xxh64(record.data(), record.size());
}

std::string KeyText(uint64_t key) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(key));
  return buf;
}

std::string TableFileName(const std::string& cell, uint64_t key) {
  return cell + "-" + KeyText(key) + ".ctab";
}

}  // namespace ctab
