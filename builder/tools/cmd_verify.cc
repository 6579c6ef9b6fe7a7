// ctab-build verify CONFIG TABLE [--samples N] [--seed S] [--boundary M]
//                  [--motions K] [--steps T]
//
// Measures a table against the exact model (common/model/exact_check.h)
// through the runtime's C API, exactly as a controller would query it:
//   - N uniform random queries inside the workspaces: TP, TN, FP, FN and the
//     false-alarm rate FP / (FP + TN) (FP among the exactly free queries);
//   - M boundary queries: colliding configurations found by bisection
//     between a free and a colliding sample, within 1e-9 m of the collision
//     surface (the hardest place for a grid); the free side of each, 1e-9 m
//     away, gives the false-alarm rate along the boundary;
//   - K motions: straight segments, the exact model checked at T steps
//     along each; a motion where the exact model collides but
//     ctab_query_motion says free is a missed motion; one the table flags
//     while every step is exactly free is a motion false alarm (on a
//     three-valued table: T = 10^4 by default, and a flagged motion is
//     checked again at 20 T steps before it counts as a false alarm).
// A three-valued table (format version 3) promises the exact answer for
// point queries, so its uniform and boundary false positives are counted
// as failures too, and the share of queries that fell in a boundary cell
// (answered by the exact model the table carries) is reported. Motions
// through boundary cells are decided by conservative advancement with that
// model (docs/cell-model.md 6.5): never free where it collides, so missed
// motions fail; their false alarms are reported.
// Exit status 1 on any false negative or missed motion (the one
// unacceptable bug) and on any point false positive of a three-valued
// table, 2 on usage errors.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"
#include "ctab/ctab.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"

namespace ctab {
namespace {

// Bisection stops when the free and the colliding point are this close
// (Euclidean, over all robots' TCP coordinates, metres): 1e-9, far below
// any cell, so a boundary query sits on the collision surface.
constexpr double kBoundaryTolerance = 1e-9;

// Motion reference steps on a three-valued table (without --steps), and
// how much denser a motion the table flags is checked again.
constexpr uint64_t kFineSteps = 10000;
constexpr uint64_t kDenser = 20;

class Rng {  // splitmix64: reproducible for a given --seed on every platform
 public:
  explicit Rng(uint64_t s) : s_(s) {}
  double Uniform() {
    uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  uint64_t s_;
};

struct Counts {
  uint64_t tp = 0, tn = 0, fp = 0, fn = 0;
  void Add(bool exact, bool table) {
    if (exact && table) ++tp;
    else if (exact) ++fn;
    else if (table) ++fp;
    else ++tn;
  }
};

double Percent(uint64_t a, uint64_t b) { return b == 0 ? 0.0 : 100.0 * a / b; }

}  // namespace

int RunVerify(int argc, char** argv) {
  std::string config_path, table_path;
  uint64_t samples = 100000, seed = 1, boundary = 10000, motions = 1000, steps = 0;
  auto app = cli::MakeApp(
      "ctab-build verify",
      "Compares TABLE with the exact collision check of CONFIG on N uniform random\n"
      "queries, M boundary queries found by bisection to within 1e-9 m of the\n"
      "collision surface and K straight motions checked exactly at T steps each.\n"
      "Prints TP, TN, FP, FN and false-alarm rates; exits 1 on any false negative or\n"
      "missed motion, and on a three-valued table (--cells three) also on any point\n"
      "false positive.");
  app->add_option("CONFIG", config_path, "the cell config (YAML) the table was built from")
      ->required();
  app->add_option("TABLE", table_path, "the table (.ctab)")->required();
  const CLI::Validator count = cli::UintRange(0, UINT64_MAX);
  app->add_option("--samples", samples, "uniform random queries (default 100000)")
      ->check(count)
      ->type_name("N");
  cli::AddSeed(*app, &seed, "1");
  app->add_option("--boundary", boundary, "boundary queries (default 10000)")
      ->check(count)
      ->type_name("M");
  app->add_option("--motions", motions, "straight motions (default 1000)")
      ->check(count)
      ->type_name("K");
  app->add_option("--steps", steps,
                  "exact checks along each motion (default 1000, 0 = the default; 10000 on a "
                  "three-valued table, whose flagged motions are checked again 20 times denser)")
      ->check(count)
      ->type_name("T");
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;
  const bool steps_given = steps != 0;
  Result<CellConfig> config = LoadCellConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "ctab-build verify: %s\n", config.status().ToString().c_str());
    return 1;
  }
  ctab_table* t = nullptr;
  const int rc = ctab_open(table_path.c_str(), &t);
  if (rc != 0) {
    std::fprintf(stderr, "ctab-build verify: %s: %s\n", ctab_strerror(rc), ctab_last_error_detail());
    return 1;
  }
  struct Closer {
    ctab_table* t;
    ~Closer() { ctab_close(t); }
  } closer{t};
  if (ctab_config_hash(t) != ConfigHash(*config)) {
    std::fprintf(stderr,
                 "ctab-build verify: %s was not built from %s (config hash %016llx, table has "
                 "%016llx)\n",
                 table_path.c_str(), config_path.c_str(),
                 static_cast<unsigned long long>(ConfigHash(*config)),
                 static_cast<unsigned long long>(ctab_config_hash(t)));
    return 1;
  }
  // The runtime's own view of the same file, only to tell which queries of
  // a three-valued table fall in a boundary cell: the answers all come
  // from the C API above.
  std::unique_ptr<rt::Table> inner;
  {
    std::string detail;
    if (rt::Table::OpenFile(table_path, &inner, &detail) != 0) {
      std::fprintf(stderr, "ctab-build verify: %s\n", detail.c_str());
      return 1;
    }
    if (!inner->three_valued()) inner.reset();
  }
  const bool three_valued = inner != nullptr;
  // Three-valued tables decide motions through boundary cells exactly (by
  // conservative advancement), so they are held to a finer reference.
  if (!steps_given) steps = three_valued ? kFineSteps : 1000;
  const ExactChecker checker = MakeExactChecker(*config);
  const int robots = checker.robot_count();
  if (ctab_robot_count(t) != robots) {
    std::fprintf(stderr, "ctab-build verify: robot count differs between config and table\n");
    return 1;
  }
  // Table pair k <-> checker pair map[k] (by robot indices). A pair the
  // checker checks but the table lacks would be a silent false negative.
  const int pairs = ctab_pair_count(t);
  std::vector<int> map(pairs, -1);
  std::vector<bool> covered(checker.pairs().size(), false);
  for (int k = 0; k < pairs; ++k) {
    int a, b;
    ctab_pair_robots(t, k, &a, &b);
    for (size_t j = 0; j < checker.pairs().size(); ++j) {
      if (checker.pairs()[j].a == a && checker.pairs()[j].b == b) {
        map[k] = static_cast<int>(j);
        covered[j] = true;
      }
    }
  }
  for (size_t j = 0; j < covered.size(); ++j) {
    if (!covered[j]) {
      std::fprintf(stderr, "ctab-build verify: the table has no entry for pair %s-%s\n",
                   config->robots[checker.pairs()[j].a].name.c_str(),
                   config->robots[checker.pairs()[j].b].name.c_str());
      return 1;
    }
  }
  // Exact pair mask in table pair order.
  auto exact_mask = [&](const double* tcp) {
    const ExactAnswer e = checker.Check(tcp);
    uint64_t m = 0;
    for (int k = 0; k < pairs; ++k) {
      if (map[k] >= 0 && ((e.pair_mask >> map[k]) & 1)) m |= uint64_t{1} << k;
    }
    return m;
  };
  std::vector<double> lo(3 * robots), hi(3 * robots);
  for (int r = 0; r < robots; ++r) {
    for (int a = 0; a < 3; ++a) {
      lo[3 * r + a] = config->robots[r].workspace.min[a];
      hi[3 * r + a] = config->robots[r].workspace.max[a];
    }
  }
  // True if some pair of tcp lies in a boundary cell of a three-valued
  // table (not proven free, not proven colliding): the runtime asked the
  // exact model.
  // Per pair, the uniform queries in its boundary cells and in its proven
  // colliding cells; and those with some pair boundary but none proven
  // colliding (what a query that asks no pair mask leaves to the exact
  // model: a proven colliding pair answers it).
  std::vector<uint64_t> pair_boundary(pairs, 0), pair_colliding(pairs, 0);
  uint64_t exact_unsettled = 0;
  auto needs_exact = [&](const double* q, bool count = false) {
    if (!three_valued) return false;
    const rt::TableView& v = inner->view();
    uint32_t cells[3 * format::kMaxRobots];
    if (inner->CellsOf(q, cells) != 0) return false;
    bool boundary = false, colliding = false;
    for (size_t k = 0; k < v.pairs.size(); ++k) {
      uint32_t c[6];
      for (int i = 0; i < 3; ++i) {
        c[i] = cells[3 * v.pairs[k].robot_a + i];
        c[3 + i] = cells[3 * v.pairs[k].robot_b + i];
      }
      if (!rt::CellCollidesBySearch(v.pairs[k], c)) continue;
      const bool proven = rt::CellCollidesBySearch(v.colliding[k], c);
      if (count) ++(proven ? pair_colliding : pair_boundary)[k];
      colliding |= proven;
      boundary |= !proven;
    }
    if (count) exact_unsettled += boundary && !colliding;
    return boundary;
  };
  Rng rng(seed);
  auto sample = [&](double* tcp) {
    for (int i = 0; i < 3 * robots; ++i) tcp[i] = lo[i] + (hi[i] - lo[i]) * rng.Uniform();
  };

  std::printf("verify: %s against the exact model of %s (cell %s, %d pair(s)), seed %llu\n",
              table_path.c_str(), config_path.c_str(), config->cell.c_str(), pairs,
              static_cast<unsigned long long>(seed));
  std::printf("cells:    %s\n", three_valued ? "three-valued (exact point answers expected: FP 0, FN 0)"
                                             : "two-valued (conservative: FN 0 expected)");
  // 1. Uniform queries. Keep some free and colliding samples for bisection.
  Counts uniform;
  std::vector<Counts> per_pair(pairs);
  std::vector<std::vector<double>> free_pool, hit_pool;
  constexpr size_t kPool = 4096;  // endpoints to pair up for bisection
  std::vector<double> tcp(3 * robots);
  bool failed = false;
  uint64_t uniform_exact = 0;  // uniform queries in a boundary cell
  for (uint64_t i = 0; i < samples; ++i) {
    sample(tcp.data());
    uniform_exact += needs_exact(tcp.data(), /*count=*/true);
    const uint64_t e = exact_mask(tcp.data());
    uint64_t m = 0;
    const int q = ctab_query(t, tcp.data(), &m);
    if (q < 0) {
      std::fprintf(stderr, "verify: table refused a query inside the workspaces: %s\n",
                   ctab_strerror(q));
      return 1;
    }
    uniform.Add(e != 0, q == CTAB_COLLISION);
    for (int k = 0; k < pairs; ++k) per_pair[k].Add((e >> k) & 1, (m >> k) & 1);
    if ((e & ~m) != 0 && !failed) {
      failed = true;
      std::printf("FALSE NEGATIVE at");
      for (double v : tcp) std::printf(" %.17g", v);
      std::printf("\n");
    }
    if (three_valued && (m & ~e) != 0 && !failed) {
      failed = true;
      std::printf("FALSE POSITIVE (three-valued) at");
      for (double v : tcp) std::printf(" %.17g", v);
      std::printf("\n");
    }
    auto& pool = e ? hit_pool : free_pool;
    if (pool.size() < kPool) pool.push_back(tcp);
  }
  std::printf("uniform:  %llu queries  TP %llu  TN %llu  FP %llu  FN %llu  false-alarm rate %.3f%%\n",
              static_cast<unsigned long long>(samples), static_cast<unsigned long long>(uniform.tp),
              static_cast<unsigned long long>(uniform.tn), static_cast<unsigned long long>(uniform.fp),
              static_cast<unsigned long long>(uniform.fn), Percent(uniform.fp, uniform.fp + uniform.tn));
  for (int k = 0; k < pairs; ++k) {
    int a, b;
    ctab_pair_robots(t, k, &a, &b);
    const Counts& c = per_pair[k];
    std::printf("  pair %d %s-%s:  TP %llu  TN %llu  FP %llu  FN %llu  false-alarm rate %.3f%%\n", k,
                ctab_robot_name(t, a), ctab_robot_name(t, b), static_cast<unsigned long long>(c.tp),
                static_cast<unsigned long long>(c.tn), static_cast<unsigned long long>(c.fp),
                static_cast<unsigned long long>(c.fn), Percent(c.fp, c.fp + c.tn));
  }

  // 2. Boundary queries by bisection.
  // More colliding samples if the uniform phase found too few.
  for (uint64_t tries = 0; boundary > 0 && hit_pool.size() < 16 && tries < 1000000; ++tries) {
    sample(tcp.data());
    if (exact_mask(tcp.data()) != 0) hit_pool.push_back(tcp);
  }
  Counts edge_hit, edge_free;
  uint64_t done = 0, edge_exact = 0;  // edge_exact: sides in a boundary cell
  if (boundary > 0 && !hit_pool.empty() && !free_pool.empty()) {
    std::vector<double> f(3 * robots), c(3 * robots), mid(3 * robots);
    for (uint64_t i = 0; i < boundary; ++i) {
      f = free_pool[static_cast<size_t>(rng.Uniform() * free_pool.size())];
      c = hit_pool[static_cast<size_t>(rng.Uniform() * hit_pool.size())];
      // The box of workspaces is convex, so every midpoint stays inside.
      for (int it = 0; it < 200; ++it) {
        double d2 = 0;
        for (int j = 0; j < 3 * robots; ++j) d2 += (c[j] - f[j]) * (c[j] - f[j]);
        if (std::sqrt(d2) <= kBoundaryTolerance) break;
        for (int j = 0; j < 3 * robots; ++j) mid[j] = 0.5 * (f[j] + c[j]);
        (exact_mask(mid.data()) != 0 ? c : f) = mid;
      }
      const uint64_t ec = exact_mask(c.data());
      uint64_t mc = 0, mf = 0;
      const int qc = ctab_query(t, c.data(), &mc);
      const int qf = ctab_query(t, f.data(), &mf);
      edge_hit.Add(true, qc == CTAB_COLLISION);
      edge_free.Add(false, qf == CTAB_COLLISION);
      edge_exact += needs_exact(c.data());
      edge_exact += needs_exact(f.data());
      if (three_valued && qf == CTAB_COLLISION && !failed) {
        failed = true;
        std::printf("FALSE POSITIVE (boundary, three-valued) at");
        for (double v : f) std::printf(" %.17g", v);
        std::printf("\n");
      }
      if ((ec & ~mc) != 0) {
        ++edge_hit.fn;  // a pair missed even though the query as a whole was flagged
        if (!failed) {
          failed = true;
          std::printf("FALSE NEGATIVE (boundary) at");
          for (double v : c) std::printf(" %.17g", v);
          std::printf("\n");
        }
      }
      ++done;
    }
  }
  std::printf("boundary: %llu colliding queries within %g m of the collision surface: "
              "detected %llu (%.3f%%)  FN %llu\n",
              static_cast<unsigned long long>(done), kBoundaryTolerance,
              static_cast<unsigned long long>(edge_hit.tp), Percent(edge_hit.tp, done),
              static_cast<unsigned long long>(edge_hit.fn));
  std::printf("          their free sides (exactly free, within %g m): FP %llu  "
              "false-alarm rate along the boundary %.3f%%\n",
              kBoundaryTolerance, static_cast<unsigned long long>(edge_free.fp),
              Percent(edge_free.fp, done));

  // 3. Motions: half long (anywhere to anywhere), half short (within 5 % of
  // each workspace axis), so both the walk and small steps are exercised.
  uint64_t exact_hits = 0, table_hits = 0, missed = 0, motion_false_alarms = 0;
  std::vector<double> from(3 * robots), to(3 * robots), p(3 * robots);
  for (uint64_t i = 0; i < motions; ++i) {
    sample(from.data());
    sample(to.data());
    if (i % 2 == 1) {
      for (int j = 0; j < 3 * robots; ++j) {
        to[j] = std::fmin(hi[j], std::fmax(lo[j], from[j] + 0.05 * (to[j] - from[j])));
      }
    }
    auto collides_at_steps = [&](uint64_t n) {
      for (uint64_t s = 0; s <= n; ++s) {
        const double u = static_cast<double>(s) / static_cast<double>(n);
        for (int j = 0; j < 3 * robots; ++j) p[j] = from[j] + u * (to[j] - from[j]);
        if (exact_mask(p.data()) != 0) return true;
      }
      return false;
    };
    bool exact = collides_at_steps(steps);
    const int q = ctab_query_motion(t, from.data(), to.data(), nullptr);
    // A false alarm is checked again at kDenser times the steps: a contact
    // shorter than a step is a collision, not a false alarm.
    if (!exact && q == CTAB_COLLISION && three_valued) exact = collides_at_steps(kDenser * steps);
    exact_hits += exact;
    table_hits += q == CTAB_COLLISION;
    motion_false_alarms += !exact && q == CTAB_COLLISION;
    if (exact && q != CTAB_COLLISION) {
      ++missed;
      if (!failed) {
        failed = true;
        std::printf("MISSED MOTION from");
        for (double v : from) std::printf(" %.17g", v);
        std::printf(" to");
        for (double v : to) std::printf(" %.17g", v);
        std::printf("\n");
      }
    }
  }
  // Missed must stay the 5th number after "motions:" and right after
  // "free)": ci/verify-matrix reads it there.
  std::printf("motions:  %llu (exact model at %llu steps each): exact colliding %llu  table "
              "colliding %llu  missed (exact collides, table free) %llu  false alarms %llu "
              "(%.3f%% of the exactly free motions)\n",
              static_cast<unsigned long long>(motions), static_cast<unsigned long long>(steps),
              static_cast<unsigned long long>(exact_hits), static_cast<unsigned long long>(table_hits),
              static_cast<unsigned long long>(missed),
              static_cast<unsigned long long>(motion_false_alarms),
              Percent(motion_false_alarms, motions - exact_hits));
  if (three_valued) {
    // The exact model's share: what a controller pays for exact answers.
    std::printf("exact:    uniform %llu of %llu queries in boundary cells (%.3f%%)  boundary "
                "%llu of %llu sides (%.3f%%)\n",
                static_cast<unsigned long long>(uniform_exact),
                static_cast<unsigned long long>(samples), Percent(uniform_exact, samples),
                static_cast<unsigned long long>(edge_exact),
                static_cast<unsigned long long>(2 * done), Percent(edge_exact, 2 * done));
    if (pairs > 1) {
      std::printf("          uniform, some pair boundary and none proven colliding %llu (%.3f%%); "
                  "per pair boundary / proven colliding:",
                  static_cast<unsigned long long>(exact_unsettled), Percent(exact_unsettled, samples));
      for (int k = 0; k < pairs; ++k) {
        std::printf(" %d %.2f%% / %.2f%%", k, Percent(pair_boundary[k], samples),
                    Percent(pair_colliding[k], samples));
      }
      std::printf("\n");
    }
  }
  uint64_t pair_fn = 0, pair_fp = 0;
  for (const Counts& c : per_pair) {
    pair_fn += c.fn;
    pair_fp += c.fp;
  }
  const bool no_fn = uniform.fn == 0 && pair_fn == 0 && edge_hit.fn == 0 && missed == 0;
  const bool no_fp = !three_valued || (uniform.fp == 0 && pair_fp == 0 && edge_free.fp == 0);
  std::printf("result:   %s\n", !no_fn  ? "FAIL (false negatives)"
                                : !no_fp ? "FAIL (false positives on a three-valued table)"
                                : three_valued ? "PASS (no false negatives, no false positives)"
                                               : "PASS (no false negatives)");
  return no_fn && no_fp ? 0 : 1;
}

}  // namespace ctab
