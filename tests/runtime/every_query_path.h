// Every query path of an opened table asked the same queries and held to
// one reference: the cells of Table::CellsOf (the builder's mapping,
// common/grid.h) and the plain search per pair. The paths: Query (the
// kernel chosen at open), QueryPortable, every kernel variant this CPU
// runs (summary on and off), the directory of each pair that has one,
// QueryBatch through the kernel and through the portable pipeline (as on
// a CPU without AVX2), and QueryMotion (valid codes; a motion that stays
// put answers as its point (between the exact and the not-free answer on
// a three-valued table); a motion collides if an end does). Used by
// the resealing fuzz test and the libFuzzer target: whatever the reader
// accepts must survive all of it and agree.
//
// A three-valued table's reference resolves each not-free pair the way
// the format document says: proven colliding if its cell is in the
// colliding set (plain search), else the exact model of the table's own
// MODEL section (common/model's ExactChecker; an unreachable TCP counts as
// colliding). The kernels answer the not-free cells only, so they are held
// to the not-free answer.
#ifndef CTAB_TESTS_RUNTIME_EVERY_QUERY_PATH_H_
#define CTAB_TESTS_RUNTIME_EVERY_QUERY_PATH_H_

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <memory>
#include <utility>

#include "common/model/cell_bounds.h"
#include "common/model/exact_check.h"
#include "common/model/table_model.h"
#include "ctab/ctab.h"
#include "runtime/src/fast_query.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"

namespace ctab::testing {

// The exact model of a three-valued table, over its pairs; null for a
// two-valued one.
inline std::unique_ptr<ExactChecker> ReferenceModelOf(const rt::Table& t) {
  const rt::TableView& v = t.view();
  if (!v.three_valued) return nullptr;
  std::vector<RobotInfo> robots;
  for (const rt::RobotView& r : v.robots) robots.push_back({r.name, r.workspace_min, r.workspace_max});
  std::vector<RobotPair> pairs;
  for (const rt::PairView& p : v.pairs) {
    pairs.push_back({static_cast<int>(p.robot_a), static_cast<int>(p.robot_b)});
  }
  return std::make_unique<ExactChecker>(ConfigOfModel(v.cell, robots, v.grid, v.model),
                                        std::move(pairs));
}

// The reference answer and pair mask of tcp: the not-free cells, then,
// with `model` (three-valued tables), the colliding sets and the model.
inline int ReferenceAnswerOf(const rt::Table& t, const double* tcp, uint64_t* mask,
                             const ExactChecker* model = nullptr) {
  *mask = 0;
  uint32_t cells[3 * format::kMaxRobots];
  const int rc = t.CellsOf(tcp, cells);
  if (rc != 0) return rc;
  for (size_t k = 0; k < t.view().pairs.size(); ++k) {
    const rt::PairView& p = t.view().pairs[k];
    uint32_t c[6];
    for (int i = 0; i < 3; ++i) {
      c[i] = cells[3 * p.robot_a + i];
      c[3 + i] = cells[3 * p.robot_b + i];
    }
    for (int i = 0; i < 6; ++i) {
      const uint32_t n = i % 3 == 1 ? p.grid_y : p.axis_cells[i];
      if (c[i] >= n) return -1000;  // the mapping left the grid: no path may read it
    }
    const bool hit = rt::CellCollidesBySearch(p, c);
    if (!p.dir.empty() && rt::CellCollidesByDirectory(p, c) != hit) return -1001;
    if (hit) *mask |= uint64_t{1} << k;
  }
  if (model == nullptr || *mask == 0) return *mask != 0 ? CTAB_COLLISION : CTAB_FREE;
  const ExactAnswer e = model->Check(tcp);
  uint64_t out = 0;
  for (size_t k = 0; k < t.view().pairs.size(); ++k) {
    if (((*mask >> k) & 1) == 0) continue;
    const rt::PairView& p = t.view().colliding[k];
    uint32_t c[6];
    for (int i = 0; i < 3; ++i) {
      c[i] = cells[3 * p.robot_a + i];
      c[3 + i] = cells[3 * p.robot_b + i];
    }
    const bool unreachable = e.kind == AnswerKind::kInvalid &&
                             (((e.unreachable_mask >> p.robot_a) | (e.unreachable_mask >> p.robot_b)) & 1);
    // A table's CELL_BOUNDS are its claim, like its cell sets: the model
    // is asked through them (the pruned state equals the full one when the
    // boxes are bounds, cell_bounds_test; a mutant is held to its own).
    int state;
    if (t.view().cell_bounds.empty()) {
      state = model->PairState(static_cast<int>(k), tcp);
    } else {
      const rt::TableView& v = t.view();
      auto boxes = [&](uint32_t r) {
        const uint32_t* rc3 = cells + 3 * r;
        const uint64_t index = (uint64_t{rc3[0]} * v.grid[1] + rc3[1]) * v.grid[2] + rc3[2];
        return v.cell_bounds[r] + index * v.cell_bound_bodies[r] * kCellBoundBytes;
      };
      BodyCache cache;
      cache.Reset();
      state = model->PairState(static_cast<int>(k), tcp,
                               MeetingPairs(boxes(p.robot_a), v.cell_bound_bodies[p.robot_a],
                                            boxes(p.robot_b), v.cell_bound_bodies[p.robot_b]),
                               &cache);
    }
    if (rt::CellCollidesBySearch(p, c) || unreachable || state != 0) out |= uint64_t{1} << k;
  }
  *mask = out;
  return out != 0 ? CTAB_COLLISION : CTAB_FREE;
}

// Queries probing every axis's edges, cell boundaries, 0.0 and the values
// just outside, each on one axis of a random inside point, plus random
// inside points and the all-min, all-max and all-zero corners.
inline std::vector<std::vector<double>> ProbeQueries(const rt::Table& t, uint64_t seed,
                                                     int random_points) {
  const std::vector<AxisGrid>& axes = t.view().axes;
  const size_t n = axes.size();
  uint64_t s = seed;
  auto uniform = [&s] {
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  auto inside = [&] {
    std::vector<double> q(n);
    for (size_t i = 0; i < n; ++i) {
      const double v = axes[i].min + (axes[i].max - axes[i].min) * uniform();
      q[i] = v <= axes[i].max ? v : axes[i].max;
    }
    return q;
  };
  std::vector<std::vector<double>> out;
  const double inf = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const AxisGrid& g = axes[i];
    std::vector<double> values = {g.min,
                                  g.max,
                                  std::nextafter(g.min, inf),
                                  std::nextafter(g.max, -inf),
                                  0.0,
                                  -0.0,
                                  g.min + (g.max - g.min) / 2,
                                  std::nextafter(g.min, -inf),
                                  std::nextafter(g.max, inf),
                                  std::numeric_limits<double>::quiet_NaN(),
                                  inf};
    for (uint32_t j : {1u, g.cells / 2, g.cells - 1}) {
      const double edge = g.lower(j);
      values.push_back(edge);
      values.push_back(std::nextafter(edge, -inf));
      values.push_back(std::nextafter(edge, inf));
    }
    for (double v : values) {
      out.push_back(inside());
      out.back()[i] = v;
    }
  }
  for (int k = 0; k < random_points; ++k) out.push_back(inside());
  std::vector<double> lo(n), hi(n), zero(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    lo[i] = axes[i].min;
    hi[i] = axes[i].max;
  }
  out.push_back(lo);
  out.push_back(hi);
  out.push_back(zero);
  return out;
}

// "" if every path agrees with the reference on every probe query, else
// the first disagreement. Ends with t on the portable path (it checks
// that path's batch too): do not share t while this runs.
inline std::string CheckEveryQueryPath(rt::Table* t, uint64_t seed, int random_points = 64,
                                       int motions = 24) {
  const std::vector<std::vector<double>> queries = ProbeQueries(*t, seed, random_points);
  const std::unique_ptr<ExactChecker> model = ReferenceModelOf(*t);
  std::vector<int> expect(queries.size()), not_free(queries.size());
  std::vector<uint64_t> expect_mask(queries.size()), not_free_mask(queries.size());
  auto fail = [](const char* path, size_t q, int got, uint64_t got_mask, int want,
                 uint64_t want_mask) {
    return std::string(path) + ": query " + std::to_string(q) + " answered " +
           std::to_string(got) + " mask " + std::to_string(got_mask) + ", the reference " +
           std::to_string(want) + " mask " + std::to_string(want_mask);
  };
  for (size_t q = 0; q < queries.size(); ++q) {
    not_free[q] = ReferenceAnswerOf(*t, queries[q].data(), &not_free_mask[q]);
    expect[q] = model == nullptr ? not_free[q]
                                 : ReferenceAnswerOf(*t, queries[q].data(), &expect_mask[q], model.get());
    if (model == nullptr) expect_mask[q] = not_free_mask[q];
    if (expect[q] <= -1000) {
      return "query " + std::to_string(q) +
             (expect[q] == -1000 ? ": a cell outside the grid" : ": directory != search");
    }
    uint64_t m = 0;
    int r = t->Query(queries[q].data(), &m);
    if (r != expect[q] || m != expect_mask[q]) return fail("Query", q, r, m, expect[q], expect_mask[q]);
    r = t->QueryPortable(queries[q].data(), &m);
    if (r != expect[q] || m != expect_mask[q]) {
      return fail("QueryPortable", q, r, m, expect[q], expect_mask[q]);
    }
  }
  // Every kernel variant this CPU runs, whatever open chose (the not-free
  // cells: a three-valued table resolves their answer afterwards).
  for (rt::FastSummary summary : {rt::FastSummary::kOff, rt::FastSummary::kOn}) {
    rt::FastPair f;
    rt::FastMulti multi;
    const rt::QueryFn fn = rt::SelectFastQuery(t->view(), &f, rt::FastIsa::kBest, summary, &multi);
    if (fn == nullptr) continue;
    for (size_t q = 0; q < queries.size(); ++q) {
      uint64_t m = 0;
      const int r = fn(&f, queries[q].data(), &m);
      if (r != not_free[q] || m != not_free_mask[q]) {
        return fail(summary == rt::FastSummary::kOn ? "kernel with summary" : "kernel", q, r, m,
                    not_free[q], not_free_mask[q]);
      }
    }
  }
  std::vector<double> flat;
  for (const std::vector<double>& q : queries) flat.insert(flat.end(), q.begin(), q.end());
  std::vector<int> results(queries.size());
  std::vector<uint64_t> masks(queries.size());
  for (int portable = 0; portable < 2; ++portable) {
    if (portable == 1) t->UsePortableQueryForTesting();
    if (t->QueryBatch(queries.size(), flat.data(), results.data(), masks.data()) != 0) {
      return "QueryBatch refused a batch";
    }
    for (size_t q = 0; q < queries.size(); ++q) {
      // The batch reports pairs for one-pair tables as the mask too.
      if (results[q] != expect[q] || masks[q] != expect_mask[q]) {
        return fail(portable ? "portable QueryBatch" : "QueryBatch", q, results[q], masks[q],
                    expect[q], expect_mask[q]);
      }
    }
  }
  // Motions between inside probes (both ends answered free or colliding).
  std::vector<size_t> inside;
  for (size_t q = 0; q < queries.size(); ++q) {
    if (expect[q] >= 0) inside.push_back(q);
  }
  for (int k = 0; k < motions && !inside.empty(); ++k) {
    const size_t a = inside[(static_cast<size_t>(k) * 7919u + seed) % inside.size()];
    const size_t b = inside[(static_cast<size_t>(k) * 104729u + seed / 3) % inside.size()];
    uint64_t m = 0;
    const int r = t->QueryMotion(queries[a].data(), queries[b].data(), &m);
    if (r != CTAB_FREE && r != CTAB_COLLISION) {
      return "QueryMotion " + std::to_string(a) + " -> " + std::to_string(b) + " answered " +
             std::to_string(r);
    }
    // Both ends lie on the segment: a colliding pair at an end collides.
    if ((m & (expect_mask[a] | expect_mask[b])) != (expect_mask[a] | expect_mask[b])) {
      return "QueryMotion " + std::to_string(a) + " -> " + std::to_string(b) +
             " misses an end's colliding pair (mask " + std::to_string(m) + ")";
    }
    // Standing still: on a two-valued table the not-free answer; on a
    // three-valued one boundary cells are decided by conservative
    // advancement, which reports every pair the exact model has colliding
    // and only pairs in not-free cells (it may keep a pair within its gap
    // reserve of contact, about a nanometre, colliding).
    const int still = t->QueryMotion(queries[a].data(), queries[a].data(), &m);
    if (!t->three_valued() ? still != not_free[a] || m != not_free_mask[a]
                           : (m & expect_mask[a]) != expect_mask[a] ||
                                 (m & ~not_free_mask[a]) != 0 ||
                                 (still == CTAB_COLLISION) != (m != 0)) {
      return fail("QueryMotion standing still", a, still, m, not_free[a], not_free_mask[a]);
    }
  }
  return "";
}

}  // namespace ctab::testing

#endif  // CTAB_TESTS_RUNTIME_EVERY_QUERY_PATH_H_
