#include "runtime/dds/live_table.h"

#include <chrono>
#include <thread>

namespace ctab::dds {

LoadedTable::~LoadedTable() {
  if (table != nullptr) ctab_close(table);
}

std::unique_ptr<LoadedTable> MakeLoadedTable(ctab_table* t, uint64_t version, size_t size_bytes) {
  auto lt = std::make_unique<LoadedTable>();
  lt->table = t;
  lt->version = version;
  lt->content_hash = ctab_content_hash(t);
  const char* cell = ctab_cell_name(t);
  lt->cell = cell != nullptr ? cell : "";
  lt->config_hash = ctab_config_hash(t);
  ctab_grid(t, lt->grid.data());
  int n = ctab_robot_count(t);
  for (int r = 0; r < n; ++r) {
    const char* name = ctab_robot_name(t, r);
    lt->robot_names.emplace_back(name != nullptr ? name : "");
    std::array<double, 6> ws{};
    ctab_robot_workspace(t, r, ws.data(), ws.data() + 3);
    lt->workspaces.push_back(ws);
  }
  lt->size_bytes = size_bytes;
  return lt;
}

LiveTable::LiveTable() = default;

LiveTable::~LiveTable() { delete live_.load(std::memory_order_acquire); }

const LoadedTable* LiveTable::Acquire(int slot) noexcept {
  std::atomic<const LoadedTable*>& hazard = slots_[slot].hazard;
  const LoadedTable* p = live_.load(std::memory_order_acquire);
  for (;;) {
    // seq_cst store then seq_cst load: either Swap's scan (after its
    // exchange) sees our hazard, or we see its new pointer and retry.
    hazard.store(p, std::memory_order_seq_cst);
    const LoadedTable* q = live_.load(std::memory_order_seq_cst);
    if (q == p) return p;
    p = q;
  }
}

void LiveTable::Release(int slot) noexcept {
  slots_[slot].hazard.store(nullptr, std::memory_order_release);
}

void LiveTable::Swap(std::unique_ptr<LoadedTable> next) {
  std::lock_guard<std::mutex> lock(swap_mu_);
  const LoadedTable* old = live_.exchange(next.release(), std::memory_order_seq_cst);
  if (old == nullptr) return;
  bool waited = false;
  for (;;) {
    bool held = false;
    for (const Slot& s : slots_) {
      if (s.hazard.load(std::memory_order_seq_cst) == old) held = true;
    }
    if (!held) break;
    waited = true;
    // A query holds a table for about a microsecond; 20 us polls keep this
    // thread cheap without delaying the release noticeably.
    std::this_thread::sleep_for(std::chrono::microseconds(20));
  }
  if (waited) deferred_.fetch_add(1, std::memory_order_relaxed);
  delete old;
}

}  // namespace ctab::dds
