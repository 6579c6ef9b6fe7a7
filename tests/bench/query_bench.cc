// Query latency and throughput of the runtime (ctab_query, ctab_query_batch,
// ctab_query_motion) on real or synthetic tables, with the exact check
// (ExactChecker) timed in the same run for the ratios: Latency/<table>/
// {warm,cold} (rdtsc per query; cold flushes the table's cache lines
// first), Floor and FloorLoop (the kernel cut short by stage), Loop, Batch,
// Motion{Short,Long}, MotionLatency/<table>/{sim,short,long} (p50 per
// motion), Boundary/<table> (three-valued tables: the queries the exact
// model settles), Exact{Latency,Loop}; a summary with the ratios follows.
// Run: make bench (ci/bench), or query_bench --benchmark_min_time=0.3 with
// CTAB_BENCH_TABLES="a.ctab,b.ctab" or CTAB_BENCH_TABLE_DIR (default
// <build>/bench-tables; without tables: synthetic 16^3 tables),
// CTAB_BENCH_CONFIG (the exact check's config, default
// configs/two_delta.yaml) and CTAB_BENCH_QUERIES (queries per table).
// Invariant: every table and the exact check get the same seeded queries,
// uniform in the workspaces, and each ratio is taken against the exact
// check of the same run.
// History and figures: docs/benchmarks.md.
#include <benchmark/benchmark.h>
#include <x86intrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "builder/config/cell_config.h"
#include "builder/swept/pair_plan.h"
#include "common/model/exact_check.h"
#include "common/format/table_format.h"
#include "ctab/ctab.h"
#include "runtime/src/fast_query.h"
#include "runtime/src/fast_query_ops.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"
#include "tests/runtime/synthetic_table.h"

namespace {

using ctab::testing::SplitMix;

struct BenchTable {
  std::string name;
  std::string bytes;  // synthetic tables only
  ctab_table* t = nullptr;
  std::unique_ptr<ctab::rt::Table> rt;  // for flushing its memory (cold runs)
  int robots = 0;
  std::vector<double> queries;  // g_queries x 3 * robots, uniform in the workspaces
  std::vector<double> lo, hi;
};

// Queries per table: 2^16 by default, 3 MiB of two-robot queries. That is
// MORE than a core's 2 MiB L2 (an earlier comment here said it fit), so
// the query stream competes with the table for L2: part of what Loop and
// the warm p99 measure (docs/benchmarks.md). CTAB_BENCH_QUERIES=N (a
// power of two, at least 1024; others are rounded down) changes it, e.g.
// 8192 = 384 KiB, which fits L2 next to a 1 MiB two_delta bitmap.
size_t g_queries = 1 << 16;
std::vector<std::unique_ptr<BenchTable>> g_tables;
std::unique_ptr<ctab::ExactChecker> g_exact;
std::vector<double> g_exact_queries;
std::map<std::string, double> g_summary;
double g_ns_per_tick = 0;
volatile int g_sink = 0;

double CalibrateTsc() {
  const auto t0 = std::chrono::steady_clock::now();
  const uint64_t c0 = __rdtsc();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(200)) {
  }
  const uint64_t c1 = __rdtsc();
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(c1 - c0);
}

inline uint64_t TickStart() {
  _mm_lfence();
  const uint64_t t = __rdtsc();
  _mm_lfence();
  return t;
}
inline uint64_t TickEnd() {
  unsigned aux;
  const uint64_t t = __rdtscp(&aux);
  _mm_lfence();
  return t;
}

// Cost of an empty timed region, subtracted from every sample.
uint64_t TimerOverhead() {
  std::vector<uint64_t> d(10001);
  for (auto& x : d) {
    const uint64_t a = TickStart();
    x = TickEnd() - a;
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

void FlushRange(const void* p, size_t n) {
  const char* c = static_cast<const char*>(p);
  for (size_t i = 0; i < n; i += 64) _mm_clflush(c + i);
}

void FlushTable(const ctab::rt::Table& t) {
  const ctab::rt::TableView& v = t.view();
  for (const ctab::rt::PairView& p : v.pairs) {
    FlushRange(p.codes, p.n * 8ull);
    FlushRange(p.levels, p.n);
    FlushRange(p.dir.data(), p.dir.size() * 4);
    FlushRange(p.bitmap.data(), p.bitmap.size() * 8);
    FlushRange(p.summary.data(), p.summary.size() * 8);
    if (p.interval_offsets) FlushRange(p.interval_offsets, (p.n + 1ull) * 4);
    if (p.intervals) FlushRange(p.intervals, p.interval_count * 2 * p.interval_width);
    if (p.slice_ids) FlushRange(p.slice_ids, uint64_t{p.n} * p.slice_id_width);
    if (p.slices) {
      FlushRange(p.slices, (p.slice_count - p.row_slice_count) * p.words_per_slice * 8);
    }
    if (p.row_slices) {
      FlushRange(p.row_slices,
                 ctab::format::RowSliceWords(p.row_slice_count, p.slice_rows, p.slice_cols) * 8);
    }
    FlushRange(&p, sizeof p);
  }
  FlushRange(v.pairs.data(), v.pairs.size() * sizeof(v.pairs[0]));
  FlushRange(v.robots.data(), v.robots.size() * sizeof(v.robots[0]));
  FlushRange(&v, sizeof v);
  FlushRange(&t, sizeof t);  // the Table itself: its kernel's FastPair
  _mm_mfence();
}

struct Percentiles {
  double p50, p99, p999, max;
};

Percentiles Summarize(std::vector<uint64_t>* ticks) {
  std::sort(ticks->begin(), ticks->end());
  auto at = [&](double q) {
    const size_t i = std::min(ticks->size() - 1, static_cast<size_t>(q * ticks->size()));
    return (*ticks)[i] * g_ns_per_tick;
  };
  return {at(0.5), at(0.99), at(0.999), ticks->back() * g_ns_per_tick};
}

void Report(benchmark::State& state, const std::string& key, const Percentiles& p) {
  state.counters["p50_ns"] = p.p50;
  state.counters["p99_ns"] = p.p99;
  state.counters["p99.9_ns"] = p.p999;
  state.counters["max_ns"] = p.max;
  g_summary[key + " p50"] = p.p50;
  g_summary[key + " p99"] = p.p99;
  g_summary[key + " p99.9"] = p.p999;
}

void BM_Latency(benchmark::State& state, BenchTable* bt, bool cold) {
  const uint64_t overhead = TimerOverhead();
  // Cold: flushing costs about a nanosecond per cache line of the table, so
  // big tables get fewer samples (at least 1000; p99.9 is then the maximum).
  uint64_t bytes = 0;
  for (const auto& s : bt->rt->view().sections) bytes += s.size;
  const size_t n = cold ? std::clamp<size_t>(static_cast<size_t>(4e8 / (bytes + 1)), 1000, 20000)
                        : 500000;
  const size_t stride = 3 * bt->robots;
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const double* q = &bt->queries[(i % g_queries) * stride];
      if (cold) FlushTable(*bt->rt);
      const uint64_t a = TickStart();
      acc += bt->rt->Query(q, nullptr);  // what ctab_query forwards to
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  Report(state, bt->name + (cold ? " cold" : " warm"), Summarize(&ticks));
}

// Boundary/<table>: a three-valued table's queries that some pair settles
// by the exact model (its cell is neither free nor proven colliding), each
// timed alone (warm): what the exact check costs where the runtime runs it.
void BM_Boundary(benchmark::State& state, BenchTable* bt) {
  const ctab::rt::TableView& v = bt->rt->view();
  const size_t stride = 3 * bt->robots;
  std::vector<const double*> picked;
  for (size_t i = 0; i < g_queries; ++i) {
    const double* q = &bt->queries[i * stride];
    uint32_t cells[3 * ctab::format::kMaxRobots];
    if (bt->rt->CellsOf(q, cells) != 0) continue;
    bool boundary = false;
    for (size_t k = 0; k < v.pairs.size(); ++k) {
      uint32_t c[6];
      for (int j = 0; j < 3; ++j) {
        c[j] = cells[3 * v.pairs[k].robot_a + j];
        c[3 + j] = cells[3 * v.pairs[k].robot_b + j];
      }
      boundary |= ctab::rt::CellCollidesBySearch(v.pairs[k], c) &&
                  !ctab::rt::CellCollidesBySearch(v.colliding[k], c);
    }
    if (boundary) picked.push_back(q);
  }
  if (picked.empty()) {
    state.SkipWithError("no query in a boundary cell");
    return;
  }
  const uint64_t overhead = TimerOverhead();
  const size_t n = 200000;
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const double* q = picked[i % picked.size()];
      const uint64_t a = TickStart();
      acc += bt->rt->Query(q, nullptr);
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  state.counters["share"] = static_cast<double>(picked.size()) / g_queries;
  Report(state, bt->name + " boundary", Summarize(&ticks));
}

// Kernels cut short (built from the kernels' own steps, fast_query_ops.h):
// where a single query's time goes. They answer nothing useful; each
// returns a value that depends on all its work. Stage 0 reads the query's
// first coordinate and compares it with the box; 1 maps all six cells and
// forms the folded bitmap index (no table access); 2 also reads the
// index's block state from the summary; 3 is the whole kernel.
CTAB_FAST_TARGET int FloorLoad(const void* ctx, const double* tcp, uint64_t*) noexcept {
  return tcp[0] >= static_cast<const ctab::rt::FastPair*>(ctx)->min[0];
}
CTAB_FAST_TARGET int FloorMap(const void* ctx, const double* tcp, uint64_t*) noexcept {
  const auto& f = *static_cast<const ctab::rt::FastPair*>(ctx);
  uint64_t q[3];
  const bool ok = ctab::rt::MapCells(f, tcp, q);
  return static_cast<int>(ctab::rt::FoldedIndex(f, q) & 1) + ok;
}
CTAB_FAST_TARGET int FloorSummary(const void* ctx, const double* tcp, uint64_t*) noexcept {
  const auto& f = *static_cast<const ctab::rt::FastPair*>(ctx);
  uint64_t q[3];
  const bool ok = ctab::rt::MapCells(f, tcp, q);
  const uint64_t i = ctab::rt::FoldedIndex(f, q);
  return static_cast<int>(ctab::rt::SummaryState(f.summary, i >> f.summary_shift)) + ok;
}

constexpr const char* kFloorStage[] = {"load", "map", "summary", "kernel"};

// The kernel of stage (above) for bt's table with its summary, in *f;
// nullptr if the table has no bitmap kernel with a summary.
ctab::rt::QueryFn FloorKernel(const BenchTable& bt, int stage, ctab::rt::FastPair* f) {
  const ctab::rt::QueryFn full = ctab::rt::SelectFastQuery(
      bt.rt->view(), f, ctab::rt::FastIsa::kBest, ctab::rt::FastSummary::kOn);
  if (full == nullptr || f->summary == nullptr) return nullptr;
  static constexpr ctab::rt::QueryFn kStages[] = {&FloorLoad, &FloorMap, &FloorSummary};
  return stage < 3 ? kStages[stage] : full;
}

// The latency floor: the same timed region
// as Latency/warm around the same kind of call (a kernel through a
// function pointer, ctx a FastPair) that stops after reading the query
// (load), after the mapping and index (map), after the summary's block
// state (summary), or is the whole kernel with the summary (kernel).
// Bitmap tables on a CPU that runs the kernels only.
void BM_Floor(benchmark::State& state, BenchTable* bt, int stage) {
  ctab::rt::FastPair f;
  const ctab::rt::QueryFn fn = FloorKernel(*bt, stage, &f);
  if (fn == nullptr) {
    state.SkipWithError("no bitmap kernel with a summary for this table");
    return;
  }
  ctab::rt::QueryFn volatile call = fn;  // an indirect call, as Table::Query's
  const uint64_t overhead = TimerOverhead();
  const size_t n = 500000, stride = 3 * bt->robots;
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const double* q = &bt->queries[(i % g_queries) * stride];
      const ctab::rt::QueryFn k = call;
      const uint64_t a = TickStart();
      acc += k(&f, q, nullptr);
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  Report(state, bt->name + " floor " + kFloorStage[stage], Summarize(&ticks));
}

// Loop's floor: Loop's independent queries through the same call as
// BM_Floor, stopping at the same stages.
void BM_FloorLoop(benchmark::State& state, BenchTable* bt, int stage) {
  ctab::rt::FastPair f;
  const ctab::rt::QueryFn fn = FloorKernel(*bt, stage, &f);
  if (fn == nullptr) {
    state.SkipWithError("no bitmap kernel with a summary for this table");
    return;
  }
  ctab::rt::QueryFn volatile call = fn;
  const ctab::rt::QueryFn k = call;
  const size_t stride = 3 * bt->robots;
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) acc += k(&f, &bt->queries[(i++ & (g_queries - 1)) * stride], nullptr);
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

void BM_Loop(benchmark::State& state, BenchTable* bt) {
  const size_t stride = 3 * bt->robots;
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) {
    acc += ctab_query(bt->t, &bt->queries[(i++ & (g_queries - 1)) * stride], nullptr);
  }
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

void BM_Batch(benchmark::State& state, BenchTable* bt) {
  std::vector<int> results(g_queries);
  for (auto _ : state) {
    ctab_query_batch(bt->t, g_queries, bt->queries.data(), results.data(), nullptr);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetItemsProcessed(state.iterations() * g_queries);
}

void BM_Motion(benchmark::State& state, BenchTable* bt, bool shortm) {
  const size_t stride = 3 * bt->robots;
  // Short: each coordinate moves up to 2 % of its workspace axis (a cell or
  // two at 16-32 cells); long: query i to query i + 1.
  std::vector<double> to(bt->queries.size());
  for (size_t i = 0; i < g_queries; ++i) {
    for (size_t j = 0; j < stride; ++j) {
      const double f = bt->queries[i * stride + j];
      const double other = bt->queries[((i + 1) % g_queries) * stride + j];
      to[i * stride + j] =
          shortm ? std::clamp(f + 0.02 * (other - f), bt->lo[j], bt->hi[j]) : other;
    }
  }
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) {
    const size_t k = (i++ & (g_queries - 1)) * stride;
    acc += ctab_query_motion(bt->t, &bt->queries[k], &to[k], nullptr);
  }
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

// Motion kinds: 0 sim (every TCP moves 4 mm, one 1 ms cycle at the sim's
// peak 4 m/s), 1 short (2 % of each axis), 2 long (query i to i + 1).
constexpr const char* kMotionKind[] = {"sim", "short", "long"};

std::vector<double> MotionEnds(const BenchTable& bt, int kind) {
  const size_t stride = 3 * bt.robots;
  std::vector<double> to(bt.queries.size());
  SplitMix rng(777);
  for (size_t i = 0; i < g_queries; ++i) {
    for (size_t r = 0; r < static_cast<size_t>(bt.robots); ++r) {
      double d[3], len = 0;
      for (double& x : d) {
        x = 2 * rng.Uniform() - 1;
        len += x * x;
      }
      len = std::sqrt(len) + 1e-12;
      for (size_t a = 0; a < 3; ++a) {
        const size_t j = 3 * r + a;
        const double f = bt.queries[i * stride + j];
        const double other = bt.queries[((i + 1) % g_queries) * stride + j];
        const double v = kind == 0 ? f + 0.004 * d[a] / len : kind == 1 ? f + 0.02 * (other - f) : other;
        to[i * stride + j] = std::clamp(v, bt.lo[j], bt.hi[j]);
      }
    }
  }
  return to;
}

// Per-motion latency (rdtsc, as Latency/warm): p50, p99, p99.9 of
// ctab_query_motion over the table's queries and MotionEnds.
void BM_MotionLatency(benchmark::State& state, BenchTable* bt, int kind) {
  const uint64_t overhead = TimerOverhead();
  const size_t stride = 3 * bt->robots;
  const std::vector<double> to = MotionEnds(*bt, kind);
  const size_t n = std::min<size_t>(g_queries, 20000);
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const size_t k = i * stride;
      const uint64_t a = TickStart();
      acc += ctab_query_motion(bt->t, &bt->queries[k], &to[k], nullptr);
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  Report(state, bt->name + " motion " + kMotionKind[kind], Summarize(&ticks));
}

void BM_ExactLatency(benchmark::State& state) {
  const uint64_t overhead = TimerOverhead();
  const size_t n = 100000, stride = 3 * g_exact->robot_count();
  std::vector<uint64_t> ticks(n);
  for (auto _ : state) {
    int acc = 0;
    for (size_t i = 0; i < n; ++i) {
      const uint64_t a = TickStart();
      acc += static_cast<int>(g_exact->Check(&g_exact_queries[(i % g_queries) * stride]).kind);
      const uint64_t b = TickEnd();
      ticks[i] = b - a > overhead ? b - a - overhead : 0;
    }
    g_sink = acc;
  }
  Report(state, "exact", Summarize(&ticks));
}

void BM_ExactLoop(benchmark::State& state) {
  const size_t stride = 3 * g_exact->robot_count();
  size_t i = 0;
  int acc = 0;
  for (auto _ : state) {
    acc += static_cast<int>(g_exact->Check(&g_exact_queries[(i++ & (g_queries - 1)) * stride]).kind);
  }
  g_sink = acc;
  state.SetItemsProcessed(state.iterations());
}

void FillQueries(BenchTable* bt) {
  bt->robots = ctab_robot_count(bt->t);
  bt->lo.resize(3 * bt->robots);
  bt->hi.resize(3 * bt->robots);
  for (int r = 0; r < bt->robots; ++r) ctab_robot_workspace(bt->t, r, &bt->lo[3 * r], &bt->hi[3 * r]);
  SplitMix rng(12345);
  bt->queries.resize(g_queries * 3 * bt->robots);
  for (size_t i = 0; i < bt->queries.size(); ++i) {
    const size_t j = i % (3 * bt->robots);
    bt->queries[i] = bt->lo[j] + (bt->hi[j] - bt->lo[j]) * rng.Uniform();
  }
}

bool AddFile(const std::string& path) {
  auto bt = std::make_unique<BenchTable>();
  bt->name = std::filesystem::path(path).stem().string();
  std::string detail;
  if (ctab_open(path.c_str(), &bt->t) != 0 ||
      ctab::rt::Table::OpenFile(path, &bt->rt, &detail) != 0) {
    std::fprintf(stderr, "query_bench: cannot open %s: %s\n", path.c_str(), ctab_last_error_detail());
    return false;
  }
  FillQueries(bt.get());
  g_tables.push_back(std::move(bt));
  return true;
}

void AddSynthetic() {
  using ctab::Layout;
  const std::vector<std::pair<std::string, ctab::testing::PairSpec>> specs = {
      {"synthetic16_6d", {0, 1, Layout::k6D, {2, 5}, true, true}},
      {"synthetic16_5d", {0, 1, Layout::k5D, {5, 0}, true, true}},
      {"synthetic16_4d", {0, 1, Layout::k4D, {2, 5}, true, true}},
  };
  for (const auto& [name, spec] : specs) {
    auto bt = std::make_unique<BenchTable>();
    bt->name = name;
    auto s = ctab::testing::MakeSyntheticTable(2, {16, 16, 16}, {spec}, 7, 12, 20000);
    bt->bytes = *ctab::SerializeTable(s.content);
    std::string detail;
    ctab_open_memory(bt->bytes.data(), bt->bytes.size(), &bt->t);
    ctab::rt::Table::OpenMemory(bt->bytes.data(), bt->bytes.size(), &bt->rt, &detail);
    FillQueries(bt.get());
    g_tables.push_back(std::move(bt));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (const char* n = std::getenv("CTAB_BENCH_QUERIES")) {
    const size_t want = std::max<size_t>(std::strtoull(n, nullptr, 10), 1024);
    g_queries = size_t{1} << (63 - __builtin_clzll(want));  // power of two: the loops mask
  }
  g_ns_per_tick = CalibrateTsc();
  std::vector<std::string> paths;
  if (const char* list = std::getenv("CTAB_BENCH_TABLES")) {
    std::string s = list;
    for (size_t b = 0, e; b <= s.size(); b = e + 1) {
      e = s.find(',', b);
      if (e == std::string::npos) e = s.size();
      if (e > b) paths.push_back(s.substr(b, e - b));
    }
  } else {
    const char* d = std::getenv("CTAB_BENCH_TABLE_DIR");
    const std::filesystem::path dir = d ? d : std::string(CTAB_BINARY_DIR) + "/bench-tables";
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".ctab") paths.push_back(e.path().string());
    }
    std::sort(paths.begin(), paths.end());
  }
  for (const auto& p : paths) AddFile(p);
  if (g_tables.empty()) {
    std::fprintf(stderr, "query_bench: no tables given; using synthetic 16^3 tables\n");
    AddSynthetic();
  }
  const char* cfg = std::getenv("CTAB_BENCH_CONFIG");
  const std::string config_path = cfg ? cfg : std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml";
  ctab::Result<ctab::CellConfig> config = ctab::LoadCellConfig(config_path);
  if (config.ok()) {
    g_exact = std::make_unique<ctab::ExactChecker>(ctab::MakeExactChecker(*config));
    SplitMix rng(12345);
    const int robots = g_exact->robot_count();
    g_exact_queries.resize(g_queries * 3 * robots);
    for (size_t i = 0; i < g_exact_queries.size(); ++i) {
      const int r = static_cast<int>((i % (3 * robots)) / 3), a = static_cast<int>(i % 3);
      const double lo = config->robots[r].workspace.min[a], hi = config->robots[r].workspace.max[a];
      g_exact_queries[i] = lo + (hi - lo) * rng.Uniform();
    }
    benchmark::RegisterBenchmark("ExactLatency", BM_ExactLatency)->Iterations(1)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("ExactLoop", BM_ExactLoop);
  } else {
    std::fprintf(stderr, "query_bench: no exact check: %s\n", config.status().ToString().c_str());
  }
  for (auto& t : g_tables) {
    BenchTable* bt = t.get();
    benchmark::RegisterBenchmark(("Latency/" + bt->name + "/warm").c_str(), BM_Latency, bt, false)
        ->Iterations(1)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("Latency/" + bt->name + "/cold").c_str(), BM_Latency, bt, true)
        ->Iterations(1)->Unit(benchmark::kMillisecond);
    if (ctab::rt::CpuRunsFastQuery() && !bt->rt->view().pairs.empty() &&
        !bt->rt->view().pairs[0].summary.empty()) {
      for (int stage = 0; stage < 4; ++stage) {
        benchmark::RegisterBenchmark(("Floor/" + bt->name + "/" + kFloorStage[stage]).c_str(), BM_Floor,
                                     bt, stage)
            ->Iterations(1)->Unit(benchmark::kMillisecond);
        benchmark::RegisterBenchmark(("FloorLoop/" + bt->name + "/" + kFloorStage[stage]).c_str(),
                                     BM_FloorLoop, bt, stage);
      }
    }
    if (bt->rt->three_valued()) {
      benchmark::RegisterBenchmark(("Boundary/" + bt->name).c_str(), BM_Boundary, bt)
          ->Iterations(1)->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark(("Loop/" + bt->name).c_str(), BM_Loop, bt);
    benchmark::RegisterBenchmark(("Batch/" + bt->name).c_str(), BM_Batch, bt);
    benchmark::RegisterBenchmark(("MotionShort/" + bt->name).c_str(), BM_Motion, bt, true);
    benchmark::RegisterBenchmark(("MotionLong/" + bt->name).c_str(), BM_Motion, bt, false);
    for (int kind = 0; kind < 3; ++kind) {
      benchmark::RegisterBenchmark(("MotionLatency/" + bt->name + "/" + kMotionKind[kind]).c_str(),
                                   BM_MotionLatency, bt, kind)
          ->Iterations(1)->Unit(benchmark::kMillisecond);
    }
  }
  // Loop/Batch per-query cost for the summary, from a reporter hook.
  class Collector : public benchmark::ConsoleReporter {
   public:
    void ReportRuns(const std::vector<Run>& runs) override {
      for (const Run& r : runs) {
        const std::string n = r.benchmark_name();
        if (r.iterations > 0 && (n.rfind("Loop", 0) == 0 || n.rfind("ExactLoop", 0) == 0 ||
                                 n.rfind("FloorLoop", 0) == 0 ||
                                 n.rfind("Batch", 0) == 0 || n.rfind("Motion", 0) == 0)) {
          auto it = r.counters.find("items_per_second");
          if (it != r.counters.end() && it->second.value > 0) g_summary[n + " ns"] = 1e9 / it->second.value;
        }
      }
      ConsoleReporter::ReportRuns(runs);
    }
  } reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf("\nsummary (ns per query; ratios against the exact check in this run)\n");
  const double ex50 = g_summary.count("exact p50") ? g_summary["exact p50"] : 0;
  const double exloop = g_summary.count("ExactLoop ns") ? g_summary["ExactLoop ns"] : 0;
  if (ex50 > 0) {
    std::printf("  exact check: p50 %.0f  p99 %.0f  p99.9 %.0f  loop %.0f\n", ex50,
                g_summary["exact p99"], g_summary["exact p99.9"], exloop);
  }
  for (auto& t : g_tables) {
    const std::string& n = t->name;
    const double w50 = g_summary[n + " warm p50"], loop = g_summary["Loop/" + n + " ns"];
    const double batch = g_summary["Batch/" + n + " ns"];
    std::printf("  %-22s warm p50 %5.1f p99 %6.1f p99.9 %6.1f | cold p50 %6.1f p99 %6.1f p99.9 %6.1f |"
                " loop %5.1f  batch %5.1f (%.1f M/s) | motion short %.0f long %.0f",
                n.c_str(), w50, g_summary[n + " warm p99"], g_summary[n + " warm p99.9"],
                g_summary[n + " cold p50"], g_summary[n + " cold p99"], g_summary[n + " cold p99.9"],
                loop, batch, batch > 0 ? 1e3 / batch : 0, g_summary["MotionShort/" + n + " ns"],
                g_summary["MotionLong/" + n + " ns"]);
    if (g_summary.count(n + " motion sim p50")) {
      std::printf(" | motion p50/p99 sim %.0f/%.0f short %.0f/%.0f long %.0f/%.0f",
                  g_summary[n + " motion sim p50"], g_summary[n + " motion sim p99"],
                  g_summary[n + " motion short p50"], g_summary[n + " motion short p99"],
                  g_summary[n + " motion long p50"], g_summary[n + " motion long p99"]);
    }
    if (ex50 > 0 && w50 > 0 && loop > 0) {
      std::printf(" | exact/table: p50 %.0fx loop %.0fx", ex50 / w50, exloop / loop);
    }
    std::printf("\n");
    if (g_summary.count(n + " floor load p50")) {
      std::printf("  %-22s floor p50: load %.1f  map %.1f  summary %.1f  kernel %.1f"
                  " (p50 %.0fx needs %.1f)\n",
                  "", g_summary[n + " floor load p50"], g_summary[n + " floor map p50"],
                  g_summary[n + " floor summary p50"], g_summary[n + " floor kernel p50"],
                  50.0, ex50 / 50);
      const std::string fl = "FloorLoop/" + n + "/";
      std::printf("  %-22s floor loop: load %.1f  map %.1f  summary %.1f  kernel %.1f"
                  " (loop 100x needs %.1f)\n",
                  "", g_summary[fl + "load ns"], g_summary[fl + "map ns"],
                  g_summary[fl + "summary ns"], g_summary[fl + "kernel ns"], exloop / 100);
    }
  }
  for (auto& t : g_tables) ctab_close(t->t);
  return 0;
}
