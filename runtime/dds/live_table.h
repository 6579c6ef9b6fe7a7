// The live table of a server and its hot swap.
//
// Query threads read the live table through a hazard slot each: Acquire()
// publishes the pointer it is about to use and re-checks that it is still
// live; Swap() exchanges the pointer and then waits (on the swapping
// thread, never on a query thread) until no slot holds the old table
// before closing it. The query path is a load, a store and a load: no
// lock, no allocation, no waiting (it retries only if a swap happened in
// between, at most once per swap). A query therefore always sees one whole
// table, old or new, and no table is closed under a running query.
//
// Thread safety: Acquire/Release from up to kMaxReaders threads, each with
// its own slot; Swap/Current from one managing thread at a time (Swap takes
// an internal mutex that readers never touch).
#ifndef CTAB_RUNTIME_DDS_LIVE_TABLE_H_
#define CTAB_RUNTIME_DDS_LIVE_TABLE_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "ctab/ctab.h"

namespace ctab::dds {

// A verified, opened table and what the service knows about it. Owns the
// ctab_table (closed in the destructor).
struct LoadedTable {
  ctab_table* table = nullptr;
  uint64_t version = 0;  // 0 = an unversioned file given with --table
  uint64_t content_hash = 0;
  std::string cell;
  std::vector<std::string> robot_names;
  // The cell model (version_check.h CellModel): config hash, grid, each
  // robot's workspace box (min xyz, max xyz).
  uint64_t config_hash = 0;
  std::array<uint32_t, 3> grid{};
  std::vector<std::array<double, 6>> workspaces;
  size_t size_bytes = 0;

  LoadedTable() = default;
  LoadedTable(const LoadedTable&) = delete;
  LoadedTable& operator=(const LoadedTable&) = delete;
  ~LoadedTable();
  int robot_count() const { return static_cast<int>(robot_names.size()); }
};

// Wraps an opened table (takes ownership of t) and reads its names and model.
std::unique_ptr<LoadedTable> MakeLoadedTable(ctab_table* t, uint64_t version, size_t size_bytes);

class LiveTable {
 public:
  // Query threads per server: the server uses one; tests use more.
  static constexpr int kMaxReaders = 8;

  LiveTable();
  ~LiveTable();  // REQUIRES: no slot held
  LiveTable(const LiveTable&) = delete;
  LiveTable& operator=(const LiveTable&) = delete;

  // The live table (nullptr if none) protected until Release(slot).
  // REQUIRES: 0 <= slot < kMaxReaders, slot used by this thread only,
  // not already acquired.
  const LoadedTable* Acquire(int slot) noexcept;
  void Release(int slot) noexcept;

  // Makes `next` live, then closes the previous table once no reader holds
  // it. Returns after the previous table is released.
  void Swap(std::unique_ptr<LoadedTable> next);

  // The live table as seen by the managing thread (valid until its next
  // Swap). Not for query threads.
  const LoadedTable* Current() const noexcept { return live_.load(std::memory_order_acquire); }

  // Swaps that had to wait for a reader to let go of the old table (a
  // statistic for tests and benchmarks: proves the deferral is exercised).
  uint64_t deferred_releases() const { return deferred_.load(std::memory_order_relaxed); }

 private:
  // One cache line per slot: readers on different cores do not share lines.
  struct alignas(64) Slot {
    std::atomic<const LoadedTable*> hazard{nullptr};
  };
  std::atomic<const LoadedTable*> live_{nullptr};
  Slot slots_[kMaxReaders];
  std::mutex swap_mu_;
  std::atomic<uint64_t> deferred_{0};
};

}  // namespace ctab::dds

#endif  // CTAB_RUNTIME_DDS_LIVE_TABLE_H_
