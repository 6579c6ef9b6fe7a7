// Signatures of the tables a server loads from disk under --trust (the
// versions it receives are checked in version_check.h):
//
// - Cache entries: an accepted version's signature is kept beside its entry
//   as "<entry>.sig" (written, synced and renamed into place before the
//   entry itself, so an entry never exists without it except after a crash
//   between the two, when the entry is simply refused). On load, every
//   entry's bytes are read once and the signature is checked against them
//   (the cell, the entry's version, the digest) before they are parsed; the
//   table that serves is opened from those same bytes.
// - The --table file: it needs TABLE.sig and serves as the version its
//   signature names.
#ifndef CTAB_RUNTIME_DDS_SIGNED_TABLES_H_
#define CTAB_RUNTIME_DDS_SIGNED_TABLES_H_

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "common/trust/trusted_keys.h"
#include "runtime/dds/live_table.h"
#include "runtime/dds/table_cache.h"
#include "runtime/dds/version_check.h"

namespace ctab::dds {

// "<entry path>.sig".
std::string EntrySignaturePath(const TableCache& cache, uint64_t version);

// Writes version's signature beside its (future) entry, and removes the
// signature files of entries that no longer exist.
Status StoreEntrySignature(const TableCache& cache, uint64_t version, std::string_view signature);

// The newest cache entry that passes under trusted keys, newest first: its
// bytes (at most max_bytes) are read once and its stored signature is
// checked against them (this cell, the entry's version, the digest) before
// they are parsed; the table is opened from those bytes and must be of the
// signed config hash, carry at most kMaxRobots robots and be of `model`
// (nullptr: any) unless signed as a model change. notes gets one line per
// skipped entry, as TableCache::LoadNewest's; signer the key id.
Result<std::unique_ptr<LoadedTable>> LoadNewestSignedEntry(const trust::TrustedKeys& trusted,
                                                           const TableCache& cache,
                                                           const std::string& cell,
                                                           uint64_t max_bytes,
                                                           const CellModel* model,
                                                           std::vector<std::string>* notes,
                                                           std::string* signer);

// The --table file under trusted keys: TABLE.sig must verify (cell, its
// config hash; the version is the signed one). The table is opened from
// the bytes that were verified. signer gets the key id.
Result<std::unique_ptr<LoadedTable>> OpenSignedTable(const trust::TrustedKeys& trusted,
                                                     const std::string& path,
                                                     const std::string& cell, uint64_t max_bytes,
                                                     std::string* signer);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_SIGNED_TABLES_H_
