// The order in which the robots of the simulated cell decide each cycle
// (sim_state.h, cell_sim.h): config order, except that a robot which has
// gone SimOptions::starvation_seconds without a pick moves ahead of every
// robot that has not, the longest waiting first, and stays there until it
// picks. With a strict config order the lowest robots of a crowded cell
// (four_delta_conveyor's far side) retreat whenever a higher robot's plan
// comes near and give up nearly every item.
//
// Why any order keeps the cell free of deadlock: the argument of
// cell_layout.cc needs every lower robot's home clear of every higher
// robot's operating box; with any_order_ every robot's home is clear of
// every other robot's box, so it holds for each order. Why the order
// settles (no livelock): the robot at the top is the one whose last pick
// is oldest, and it stays at the top (the others' waits grow with its own)
// until it picks, deciding as the highest robot always did: nothing holds
// it but its own plan. Safety does not depend on the order at all: every
// executed step is a motion the table answered free (cell_sim.cc).
#include "runtime/sim/sim_state.h"

namespace ctab::sim::detail {

void Sim::UpdatePriorities() {
  const int n = static_cast<int>(robots_.size());
  if (order_.size() != robots_.size()) {
    order_.resize(n);
    waiting_since_.assign(n, t_);
    picks_seen_.assign(n, 0);
    promoted_.assign(n, 0);
    for (int r = 0; r < n; ++r) order_[r] = r;
  }
  for (int r = 0; r < n; ++r) {
    if (robots_[r].stats.picks != picks_seen_[r]) {
      picks_seen_[r] = robots_[r].stats.picks;
      waiting_since_[r] = t_;
    }
  }
  if (!any_order_ || !(o_.starvation_seconds > 0)) return;  // config order
  std::vector<int> order(n);
  for (int r = 0; r < n; ++r) order[r] = r;
  auto starving = [&](int r) { return t_ - waiting_since_[r] >= o_.starvation_seconds; };
  // Starving robots first, the oldest last pick first; ties and the rest
  // in config order.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const bool sa = starving(a), sb = starving(b);
    if (sa != sb) return sa;
    return sa && waiting_since_[a] < waiting_since_[b];
  });
  for (int r = 0; r < n; ++r) {
    const bool now = starving(r);
    if (now && !promoted_[r]) ++robots_[r].stats.promotions;
    promoted_[r] = now;
  }
  order_ = std::move(order);
}

}  // namespace ctab::sim::detail
