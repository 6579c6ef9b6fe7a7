// Signatures of the tables a server loads from disk under --trust (the
// versions it receives are checked in version_check.h):
//
// - Cache entries: an accepted version's signature is kept beside its entry
//   as "<entry>.sig" (written, synced and renamed into place before the
//   entry itself, so an entry never exists without it except after a crash
//   between the two, when the entry is simply refused). On load, every
//   entry's bytes are read once, the signature is checked against them (the
//   cell, the entry's version, the table's config hash) and the table that
//   serves is opened from those same bytes, not from the file again.
// - The --table file: it needs TABLE.sig and serves as the version its
//   signature names.
#ifndef CTAB_RUNTIME_DDS_SIGNED_TABLES_H_
#define CTAB_RUNTIME_DDS_SIGNED_TABLES_H_

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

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

// The check of one cache entry under trusted keys, for TableCache::LoadNewest.
// Check() verifies the entry and keeps the table opened from the verified
// bytes; TakeVerified() hands that table over in place of the one
// LoadNewest returned (same entry).
class SignedEntryCheck {
 public:
  SignedEntryCheck(const trust::TrustedKeys& trusted, const TableCache& cache, std::string cell,
                   uint64_t max_bytes)
      : trusted_(trusted), cache_(cache), cell_(std::move(cell)), max_bytes_(max_bytes) {}

  // "" if the entry may serve: signed by a trusted key for this cell, this
  // version and the table's model, and either of the served model or signed
  // as a model change. model may be nullptr.
  std::string Check(const LoadedTable& t, const CellModel* model);
  // The verified table of the entry LoadNewest returned (loaded), which
  // must be the one Check accepted last.
  std::unique_ptr<LoadedTable> TakeVerified(std::unique_ptr<LoadedTable> loaded);
  const std::string& signer() const { return signer_; }

 private:
  const trust::TrustedKeys& trusted_;
  const TableCache& cache_;
  std::string cell_;
  uint64_t max_bytes_;
  std::unique_ptr<LoadedTable> verified_;
  std::string signer_;
};

// The --table file under trusted keys: TABLE.sig must verify (cell, its
// config hash; the version is the signed one). The table is opened from
// the bytes that were verified. signer gets the key id.
Result<std::unique_ptr<LoadedTable>> OpenSignedTable(const trust::TrustedKeys& trusted,
                                                     const std::string& path,
                                                     const std::string& cell, uint64_t max_bytes,
                                                     std::string* signer);

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_SIGNED_TABLES_H_
