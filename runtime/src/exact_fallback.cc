#include "runtime/src/exact_fallback.h"

#include <array>
#include <bit>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/model/cell_bounds.h"
#include "common/model/exact_check.h"
#include "common/model/table_model.h"

namespace ctab::rt {

struct ExactFallback::Impl {
  explicit Impl(const TableView& view, std::vector<RobotPair> pairs)
      : checker(ConfigOfModel(view.cell, Infos(view), view.grid, view.model), std::move(pairs)) {}
  static std::vector<RobotInfo> Infos(const TableView& view) {
    std::vector<RobotInfo> out;
    for (const RobotView& r : view.robots) out.push_back({r.name, r.workspace_min, r.workspace_max});
    return out;
  }
  ExactChecker checker;
  // The robots' cell bounds (view.cell_bounds; empty if the table has none),
  // the grid to index them, each pair's robots.
  std::vector<const uint8_t*> bounds;
  std::vector<int> bodies;
  std::array<uint32_t, 3> grid{};
  std::vector<RobotPair> pairs;
};

ExactFallback::ExactFallback(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ExactFallback::~ExactFallback() = default;

std::unique_ptr<ExactFallback> ExactFallback::Create(const TableView& view) {
  try {
    std::vector<RobotPair> pairs;
    for (const PairView& p : view.pairs) {
      pairs.push_back({static_cast<int>(p.robot_a), static_cast<int>(p.robot_b)});
    }
    auto impl = std::make_unique<Impl>(view, pairs);
    impl->bounds = view.cell_bounds;
    impl->bodies = view.cell_bound_bodies;
    impl->grid = view.grid;
    impl->pairs = std::move(pairs);
    return std::unique_ptr<ExactFallback>(new ExactFallback(std::move(impl)));
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

const ExactChecker& ExactFallback::checker() const { return impl_->checker; }

bool ExactFallback::PairCollides(int k, const double* tcp) const noexcept {
  // Unreachable (-1) counts as colliding, see the header.
  return impl_->checker.PairState(k, tcp) != 0;
}

}  // namespace ctab::rt

namespace ctab::rt {

uint64_t ExactFallback::Collisions(const double* tcp, const uint32_t* cells,
                                   uint64_t pairs) const noexcept {
  const Impl& m = *impl_;
  const bool pruned = !m.bounds.empty();
  auto cell_of = [&](int r) {
    const uint32_t* c = cells + 3 * r;
    const uint64_t index = (uint64_t{c[0]} * m.grid[1] + c[1]) * m.grid[2] + c[2];
    return m.bounds[r] + index * m.bodies[r] * kCellBoundBytes;
  };
  auto mask_of = [&](int k) {
    const RobotPair& p = m.pairs[k];
    return pruned ? MeetingPairs(cell_of(p.a), m.bodies[p.a], cell_of(p.b), m.bodies[p.b])
                  : AllBodyPairs(m.checker.body_count(p.a), m.checker.body_count(p.b));
  };
  if ((pairs & (pairs - 1)) == 0) {
    // One pair (every two-robot query): its bodies and the scalar tests,
    // which for the few body pairs of one pair beat a lanes call.
    if (pairs == 0) return 0;
    const int k = std::countr_zero(pairs);
    // Per thread: a BodyCache holds ~18 KB of boxes, which a query must not
    // initialise; Reset clears only which bodies are computed.
    thread_local BodyCache cache;
    cache.Reset();
    // Unreachable (-1) counts as colliding, as in PairCollides.
    return m.checker.PairState(k, tcp, mask_of(k), &cache) != 0 ? pairs : 0;
  }
  // Several pairs in one call: each robot's bodies once, all arms side by
  // side, and the body pairs of all pairs in SAT lanes.
  int ks[64];
  // Not initialised (64 masks are ~1.7 KB): each is assigned before use.
  union Masks {
    Masks() {}
    BodyPairMask m[64];
  } storage;
  static_assert(std::is_trivially_copyable_v<BodyPairMask> &&
                std::is_trivially_destructible_v<BodyPairMask>);
  int n = 0;
  for (uint64_t rest = pairs; rest != 0; rest &= rest - 1) {
    const int k = std::countr_zero(rest);
    ks[n] = k;
    storage.m[n++] = mask_of(k);
  }
  int states[64];
  m.checker.QueryPairStates(tcp, ks, storage.m, n, states);
  uint64_t out = 0;
  // Unreachable (-1) counts as colliding, as in PairCollides.
  for (int i = 0; i < n; ++i) out |= uint64_t{states[i] != 0} << ks[i];
  return out;
}

int ExactFallback::MaxGroup() { return kMaxPairStates; }

void ExactFallback::PrefetchPair(int k, const uint32_t* cells) const noexcept {
  const Impl& m = *impl_;
  if (m.bounds.empty()) return;
  for (const int r : {m.pairs[k].a, m.pairs[k].b}) {
    const uint32_t* c = cells + 3 * r;
    const uint64_t index = (uint64_t{c[0]} * m.grid[1] + c[1]) * m.grid[2] + c[2];
    __builtin_prefetch(m.bounds[r] + index * m.bodies[r] * kCellBoundBytes);
  }
}

uint32_t ExactFallback::PairCollisions(int k, const double* const* tcp,
                                       const uint32_t* const* cells, int n) const noexcept {
  const Impl& m = *impl_;
  const RobotPair& p = m.pairs[k];
  BodyPairMask masks[kMaxPairStates];
  if (!m.bounds.empty()) {
    // Every query's two records first (prefetched), then their masks: the
    // records' cache misses overlap instead of queueing.
    const uint8_t* rec[kMaxPairStates][2];
    for (int q = 0; q < n; ++q) {
      for (int s = 0; s < 2; ++s) {
        const int r = s == 0 ? p.a : p.b;
        const uint32_t* c = cells[q] + 3 * r;
        const uint64_t index = (uint64_t{c[0]} * m.grid[1] + c[1]) * m.grid[2] + c[2];
        rec[q][s] = m.bounds[r] + index * m.bodies[r] * kCellBoundBytes;
        __builtin_prefetch(rec[q][s]);
      }
    }
    for (int q = 0; q < n; ++q) {
      masks[q] = MeetingPairs(rec[q][0], m.bodies[p.a], rec[q][1], m.bodies[p.b]);
    }
  } else {
    const BodyPairMask all = AllBodyPairs(m.checker.body_count(p.a), m.checker.body_count(p.b));
    for (int q = 0; q < n; ++q) masks[q] = all;
  }
  int states[kMaxPairStates];
  m.checker.PairStates(k, tcp, masks, n, states);
  uint32_t out = 0;
  // Unreachable (-1) counts as colliding, as in PairCollides.
  for (int q = 0; q < n; ++q) out |= uint32_t{states[q] != 0} << q;
  return out;
}

}  // namespace ctab::rt
