// The server's on-disk cache of accepted table versions (--cache DIR).
//
// Entry file name: "<cell>.v<version, 20 digits>.ctab", so the newest entry
// sorts last and the version survives a restart without a side file. Each
// entry is written to a temporary file in DIR, fsynced, renamed into place
// and the directory fsynced: a crash leaves either the old set of entries
// or the new one, never a partial table under an entry name. On load every
// entry is fully verified again (ctab_open) and entries that fail are
// skipped with a note, newest first: an entry is a file anyone with
// access to DIR could have replaced, so it gets a received version's checks.
//
// Thread safety: one TableCache per directory per process; not thread-safe.
#ifndef CTAB_RUNTIME_DDS_TABLE_CACHE_H_
#define CTAB_RUNTIME_DDS_TABLE_CACHE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "runtime/dds/live_table.h"

namespace ctab::dds {

class TableCache {
 public:
  // keep: entries kept per cell after a Store (older ones are removed);
  // >= 1. Two keep a fallback if the newest is damaged on disk.
  TableCache(std::string dir, std::string cell, int keep = 2);

  // Creates the directory if needed.
  Status Init();
  Status Store(uint64_t version, const void* bytes, size_t size);
  // What an entry must pass besides opening and naming the cell: "" if it
  // may serve, else the reason it is skipped (the server's size, robot,
  // version and model checks).
  using EntryCheck = std::function<std::string(const LoadedTable&)>;
  // The newest entry that opens, belongs to the cell and passes check (if
  // set); NotFound if none. notes gets one line per skipped entry.
  Result<std::unique_ptr<LoadedTable>> LoadNewest(std::vector<std::string>* notes,
                                                  const EntryCheck& check = {}) const;

  // Entries larger than this are skipped before they are opened (the
  // server's --max-table-bytes); default: no limit.
  void set_max_entry_bytes(uint64_t bytes) { max_entry_bytes_ = bytes; }

  std::string EntryPath(uint64_t version) const;
  // Versions present, ascending.
  std::vector<uint64_t> Versions() const;

 private:
  std::string dir_;
  std::string cell_;
  int keep_;
  uint64_t max_entry_bytes_ = ~uint64_t{0};
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_TABLE_CACHE_H_
