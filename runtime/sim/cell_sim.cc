#include "runtime/sim/cell_sim.h"

#include "runtime/sim/sim_state.h"

namespace ctab::sim {
namespace detail {

SimReport Sim::Run() {
  SetUpCell();
  const int n = static_cast<int>(robots_.size());
  report_.backend = backend_->Describe();
  report_.home_conflicts = CountHomeConflicts();
  // A running line: the belt is already full of items at t = 0 (as if they
  // had been arriving for one belt length's travel time).
  next_spawn_ = -(belt_x_end_ - belt_x_start_) / o_.belt_speed;
  std::uniform_real_distribution<double> jitter(0.5, 1.5);
  const uint64_t cycles = static_cast<uint64_t>(std::llround(o_.seconds / o_.dt));
  std::vector<Vec3> cur(n), next(n), prop(n), future(n), retreat(n);
  std::vector<double> curB(3 * n), toA(3 * n), fromB(3 * n), toB(3 * n), fromC(3 * n),
      toC(3 * n), last_free(3 * n), finalB(3 * n), toX(3 * n);
  std::vector<char> forced(n), moved(n);
  auto wall0 = std::chrono::steady_clock::now();
  // Wall-clock periods of paced cycles, and how many cycles a run of
  // missed deadlines took to end in a lost-service report.
  auto previous_start = wall0;
  bool previous_safe = false;
  bool missing = false;
  uint64_t first_miss_cycle = 0;

  for (uint64_t c = 0; c < cycles; ++c) {
    t_ = static_cast<double>(c) * o_.dt;
    const auto cycle_start = std::chrono::steady_clock::now();
    if (o_.realtime && c > 0) {
      const int64_t period = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 cycle_start - previous_start).count();
      report_.timing.all.Add(period);
      if (previous_safe) report_.timing.safe.Add(period);
    }
    previous_start = cycle_start;
    backend_->BeginCycle();
    const uint64_t misses_at_start = backend_->deadline_misses();
    const uint64_t queries_at_start = report_.queries;
    // In the safe state if the service was lost at any time in the cycle:
    // at its start, at its end, or for a spell in between (lost and back
    // within the cycle's queries).
    const bool lost_at_start = backend_->service_lost();
    const uint64_t lost_events_at_start = backend_->lost_events();
    // Conveyor: spawn and lose items.
    while (next_spawn_ <= t_) {
      Item it;
      it.x0 = belt_x_start_;
      it.t0 = next_spawn_;
      items_.push_back(it);
      ++report_.items_spawned;
      next_spawn_ += o_.item_period * jitter(rng_);
    }
    for (Item& it : items_) {
      if (!it.gone && it.claimed_by < 0 && it.XAt(t_, o_.belt_speed) > belt_x_end_) {
        it.gone = true;
        ++report_.items_lost;
      }
    }
    // This cycle's priority order (priority_order.cc); idle robots look
    // for work every cycle (cheap: a handful of items), in that order.
    UpdatePriorities();
    for (const int r : order_) {
      Robot& rb = robots_[r];
      if (rb.phase == Phase::kIdle && !rb.retreating && !SeekItem(r) &&
          Distance(rb.pos_W, rb.home_W) > 1e-6) {
        rb.seg = Arch(rb.pos_W, rb.home_W);
        rb.seg_t = 0;
        rb.phase = Phase::kToHome;
      }
    }
    for (int r = 0; r < n; ++r) {
      cur[r] = robots_[r].pos_W;
      forced[r] = 0;
      moved[r] = 0;
    }
    PackBase(cur, curB.data());
    bool have_free = false;
    // Rank k decides robot r = order_[k]: order_[0..k-1] are the higher
    // robots, order_[k+1..n-1] the lower ones.
    for (int k = 0; k < n; ++k) {
      const int r = order_[k];
      Robot& rb = robots_[r];
      if (forced[r]) StartRetreat(rb);
      prop[r] = Proposal(r);
      // A: this step with the higher robots' decisions, the lower ones still.
      std::vector<Vec3> a = cur;
      for (int j = 0; j < k; ++j) a[order_[j]] = next[order_[j]];
      a[r] = prop[r];
      PackBase(a, toA.data());
      MotionQuery q[3];
      int nq = 1;
      q[0] = {curB.data(), toA.data()};
      if (k > 0) {
        // B and C: the higher robots' plans over the lookahead, with this
        // robot at its proposal (B) or where it is (C).
        std::vector<Vec3> f = a, g = a;
        for (int j = 0; j < k; ++j) {
          const Robot& h = robots_[order_[j]];
          double tj = h.seg_t + o_.lookahead;
          g[order_[j]] = h.seg.At(tj);
        }
        PackBase(f, fromB.data());
        PackBase(g, toB.data());
        f[r] = cur[r];
        g[r] = cur[r];
        PackBase(f, fromC.data());
        PackBase(g, toC.data());
        q[1] = {fromB.data(), toB.data()};
        q[2] = {fromC.data(), toC.data()};
        nq = 3;
      }
      RunQueries(q, nq);
      // A question without an answer (over DDS: the deadline passed or the
      // service is lost) is no prediction: the robot pauses where it is,
      // on its plan. Retreating or replanning would give up the item it is
      // after, and it takes a free answer to move anyway.
      bool unanswered = false;
      for (int i = 0; i < nq; ++i) {
        unanswered |= q[i].status != CTAB_FREE && q[i].status != CTAB_COLLISION;
      }
      if (unanswered) {
        next[r] = cur[r];
        ++rb.stats.unanswered_holds;
        continue;
      }
      bool a_free = q[0].status == CTAB_FREE;
      // A retreat moves out of the higher robots' way: only A applies.
      bool b_free = k == 0 || rb.retreating || q[1].status == CTAB_FREE;
      if (a_free && b_free) {
        next[r] = prop[r];
        moved[r] = 1;
        last_free = toA;
        have_free = true;
        continue;
      }
      // Blocked. By a lower robot's current position? Then it must go.
      bool lower_blocks = false;
      if (!a_free && q[0].status == CTAB_COLLISION) {
        for (int j = k + 1; j < n; ++j) {
          if (PairInvolves(q[0].pairs, r, order_[j])) {
            forced[order_[j]] = 1;
            lower_blocks = true;
          }
        }
      }
      if (lower_blocks && b_free) {
        std::vector<Vec3> x = a;
        for (int j = k + 1; j < n; ++j) {
          const int lo = order_[j];
          if (!forced[lo]) continue;
          StartRetreat(robots_[lo]);
          x[lo] = robots_[lo].seg.At(robots_[lo].seg_t + o_.dt);
        }
        PackBase(x, toX.data());
        MotionQuery qx{curB.data(), toX.data()};
        RunQueries(&qx, 1);
        if (qx.status == CTAB_FREE) {
          next[r] = prop[r];
          moved[r] = 1;
          continue;  // last_free not updated: the lower robots decide later
        }
        ++rb.stats.priority_inversions;
        if (trace_ && rb.stats.priority_inversions < 5) {
          std::fprintf(stderr, "t=%.3f robot %d blocked by lower: qx=%d\n", t_, r, qx.status);
          for (int i = 0; i < n; ++i) {
            std::fprintf(stderr, "   r%d cur %.3f %.3f %.3f x %.3f %.3f %.3f phase %d retreat %d\n", i,
                         cur[i][0], cur[i][1], cur[i][2], x[i][0], x[i][1], x[i][2],
                         static_cast<int>(robots_[i].phase), robots_[i].retreating);
          }
        }
      }
      // Hold. If holding here is unsafe for the near future, retreat.
      next[r] = cur[r];
      if (trace_ && k > 0 && rb.stats.hold_cycles % 5000 == 1) {
        MotionQuery qc{curB.data(), curB.data()};
        backend_->Run(&qc, 1);
        std::fprintf(stderr, "   point query at current: %d; cur:", qc.status);
        for (int i = 0; i < 3 * n; ++i) std::fprintf(stderr, " %.4f", curB[i]);
        std::fprintf(stderr, "\n   toA:");
        for (int i = 0; i < 3 * n; ++i) std::fprintf(stderr, " %.4f", toA[i]);
        std::fprintf(stderr, "\n   cells from/to:");
        for (int i = 0; i < 3 * n; ++i) std::fprintf(stderr, " %u/%u(%.3g)", grids_[i / 3][i % 3].CellOf(curB[i]), grids_[i / 3][i % 3].CellOf(toA[i]), toA[i] - curB[i]);
        std::fprintf(stderr, "\n");
        std::fprintf(stderr, "t=%.3f robot %d holds: A=%d B=%d C=%d retreating %d seg_t %.4f dur %.4f\n", t_, r,
                     q[0].status, nq > 1 ? q[1].status : 9, nq > 2 ? q[2].status : 9, rb.retreating,
                     rb.seg_t, rb.seg.duration);
      }
      // Robot k alone takes `step` (the others as in `a`) if that motion is
      // free: then its next position, and the last query answered free.
      auto take_if_free = [&](const Vec3& step) {
        std::vector<Vec3> x = a;
        x[r] = step;
        PackBase(x, toX.data());
        MotionQuery qx{curB.data(), toX.data()};
        RunQueries(&qx, 1);
        if (qx.status != CTAB_FREE) return false;
        next[r] = step;
        moved[r] = 1;
        last_free = toX;
        have_free = true;
        return true;
      };
      if (k > 0 && q[2].status != CTAB_FREE && !rb.retreating) {
        StartRetreat(rb);
        if (take_if_free(rb.seg.At(rb.seg_t + o_.dt))) continue;
      }
      // A retreating robot whose straight way home is blocked too (the
      // table is conservative near cell boundaries) escapes sideways: the
      // first free step among "away from the higher robots", up, down and
      // the four horizontal directions. Without this the two robots could
      // wait for each other forever.
      if (k > 0 && rb.retreating && !moved[r]) {
        Vec3 away{};
        for (int j = 0; j < k; ++j) {
          for (int i = 0; i < 2; ++i) away[i] += cur[r][i] - cur[order_[j]][i];
        }
        double len = std::hypot(away[0], away[1]);
        // The last escape direction first (an escape that keeps changing
        // direction goes nowhere), then the others; directions that bring
        // it closer to the higher robots (in xy) are not tried.
        const Vec3 dirs[8] = {rb.escape_dir,
                              len > 0 ? Vec3{away[0] / len, away[1] / len, 0} : Vec3{0, 0, 1},
                              {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
        // 1 m/s escape speed: 1 mm per cycle, enough to leave a 1.6 cm
        // z cell in a few tens of cycles.
        constexpr double kEscapeStep = 0.001;
        for (const Vec3& d : dirs) {
          if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
          if (len > 0 && d[0] * away[0] + d[1] * away[1] < 0) continue;
          Vec3 step = {cur[r][0] + kEscapeStep * d[0], cur[r][1] + kEscapeStep * d[1],
                       cur[r][2] + kEscapeStep * d[2]};
          if (!rb.Contains(step)) continue;
          if (take_if_free(step)) {
            rb.escaped = true;
            rb.escape_dir = d;
            ++rb.stats.escape_steps;
            break;
          }
        }
        if (moved[r]) continue;
      }
      if (!rb.retreating) rb.replan = true;
    }
    // Final check of the whole step unless it is exactly a query answered free.
    PackBase(next, finalB.data());
    bool any_move = std::any_of(moved.begin(), moved.end(), [](char m) { return m != 0; });
    if (any_move && !(have_free && last_free == finalB)) {
      MotionQuery qf{curB.data(), finalB.data()};
      RunQueries(&qf, 1);
      if (qf.status != CTAB_FREE) {
        ++report_.fallback_holds;
        for (int r = 0; r < n; ++r) {
          if (moved[r] && r == order_[0]) ++robots_[r].stats.priority_inversions;
          moved[r] = 0;
          next[r] = cur[r];
        }
      }
    }
    // Execute.
    for (int r = 0; r < n; ++r) {
      Robot& rb = robots_[r];
      rb.pos_W = next[r];
      if (!moved[r]) {
        ++rb.stats.hold_cycles;
        if (!rb.held_last) ++rb.stats.hold_events;
      }
      if (moved[r] && rb.retreating) ++rb.stats.retreat_cycles;
      rb.held_last = !moved[r];
    }
    t_ = static_cast<double>(c + 1) * o_.dt;
    for (int r = 0; r < n; ++r) Advance(r, moved[r] != 0);
    // Ground truth at the new positions.
    PackBase(next, finalB.data());
    ExactAnswer ex = checker_.Check(finalB.data());
    if (ex.kind == AnswerKind::kCollision) {
      if (report_.actual_collisions++ == 0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "t=%.3f s: ", t_);
        report_.first_collision = buf + checker_.Format(ex);
      }
    }
    const bool went_lost = backend_->lost_events() != lost_events_at_start;
    previous_safe = lost_at_start || backend_->service_lost() || went_lost;
    if (previous_safe) ++report_.safe_state_cycles;
    const bool missed = backend_->deadline_misses() != misses_at_start;
    if (missed && !missing && !lost_at_start) {
      missing = true;
      first_miss_cycle = c;
    }
    if (went_lost) {
      const uint64_t took = missing ? c - first_miss_cycle + 1 : 1;
      ++report_.timing.detections;
      report_.timing.detect_cycles_max = std::max(report_.timing.detect_cycles_max, took);
      missing = false;
    } else if (!missed && report_.queries != queries_at_start) {
      missing = false;  // answered in time: the run of misses is over
    }
    ++report_.cycles;
    if (trace_ && c % 2000 == 0) {
      for (int r = 0; r < n; ++r) {
        const Robot& rb = robots_[r];
        std::fprintf(stderr, "T %.1f r%d phase %d retreat %d pos %.3f %.3f %.3f item %d seg kind %d t %.3f/%.3f pick [%.3f %.3f]\n", t_, r,
                     static_cast<int>(rb.phase), rb.retreating, rb.pos_W[0], rb.pos_W[1], rb.pos_W[2], rb.item,
                     static_cast<int>(rb.seg.kind), rb.seg_t, rb.seg.duration, rb.pick_x_min, rb.pick_x_max);
      }
    }
    if (o_.realtime) {
      std::this_thread::sleep_until(wall0 + std::chrono::nanoseconds(static_cast<int64_t>(
                                                t_ * 1e9)));
    }
  }
  report_.seconds = static_cast<double>(cycles) * o_.dt;
  report_.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (const Robot& rb : robots_) report_.robots.push_back(rb.stats);
  return report_;
}

}  // namespace detail

SimReport RunCellSim(const CellConfig& config, QueryBackend* backend, const SimOptions& options) {
  detail::Sim sim(config, backend, options);
  return sim.Run();
}

}  // namespace ctab::sim
