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
// Durability (the server stores a version before it goes live):
// - Store reads the entry back after the rename and compares it with the
//   bytes it was given, so an entry that exists is the version it names; a
//   short or failed write (read-only directory, full volume) is an error
//   with the reason and leaves no file behind.
// - Pruning keeps the `keep` newest entries and never removes the entry of
//   the live version (set_live_version), whatever its age.
// - RemoveStaleTemps removes the temporary files of earlier processes that
//   died mid-store (names carry the writer's pid; a file of a process that
//   still runs, another server sharing DIR, is left alone).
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
  // Writes the entry of version (see the top of this file), then prunes.
  Status Store(uint64_t version, const void* bytes, size_t size);
  // The live version's entry is never pruned.
  void set_live_version(uint64_t version) {
    has_live_ = true;
    live_version_ = version;
  }
  // Removes this cell's temporary files left by processes that no longer
  // run; notes gets one line per file removed (or that could not be).
  void RemoveStaleTemps(std::vector<std::string>* notes) const;
  // Ok if a file can be created, written (4 KiB), synced and removed in
  // DIR: a read-only or full cache is known at start, before a version
  // arrives.
  Status CheckWritable() const;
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
  std::string TempPath() const;

  int keep_;
  bool has_live_ = false;
  uint64_t live_version_ = 0;
  uint64_t max_entry_bytes_ = ~uint64_t{0};
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_TABLE_CACHE_H_
