// Build throughput of the sampler (issue 3, item 6) on two_delta_fine (32
// cells per robot axis, 1.07e9 6D cells per pair), side by side with the
// brute-force reference in the same run.
//
//   BM_FastVsBrute/T   both on the same fixed subset of blocks (64 of the
//                      plan's 4096 6D blocks, fixed random draw, 1/64 of the
//                      pair's cells), T threads each, swept bodies precomputed
//                      once outside the timing; cells/s of both (wall and
//                      CPU) and their ratio. The brute force on the whole cell
//                      would take ~10 min, so it is timed on this subset and
//                      its full-cell time extrapolated (brute_full_est_s):
//                      its cost per cell is the same everywhere.
//   BM_FullBuild/L/T/F BuildTable on the whole cell, layout L (6 or 4), T
//                      threads, symmetry folding F (0 = off: every cell
//                      sampled, the figure; 1 = the config's
//                      `symmetry: auto`, which samples half the cells of
//                      two_delta_fine and stores the same information),
//                      everything included (swept bodies, plan, shard file,
//                      merge, encode); speedup_cpu = 32^6 cells per CPU-s
//                      against the brute force's CPU rate measured on 4
//                      blocks in the same run.
//   BM_PeakRss         peak resident memory (getrusage max RSS of a fresh
//                      child that runs one 4D build) for 16 vs 32 per axis,
//                      beside the stored node count (6D cells grow 64x).
// CPU-time counters matter on a shared machine: wall time includes the
// neighbours' load.
// Run: build/tests/bench/build_bench --benchmark_filter=... (nice it).
//
// Measured 2026-12-14 (2-core shared VM, Release, one run each, medians of
// the 3 repetitions for FastVsBrute), command
//   nice <build>/tests/bench/build_bench --benchmark_filter='FastVsBrute|FullBuild'
// before = commit 5c718a5 (load 1.5-2.6 during the run), after = commit
// 939bb6a's sampler (load 2.8-3.0), run one after the other:
//                     speedup_cpu  before             after
//   FastVsBrute/1                  11.6 (62.0M/s)     20.4 (111.8M vs 5.48M cells/CPU-s)
//   FastVsBrute/2                  11.5               19.3
//   FullBuild/6/1/0                 6.8 (27.9 s CPU)  13.5 (13.6 s CPU)
//   FullBuild/6/2/0                 6.5               13.0
//   FullBuild/4/1/0                 9.5 (19.6 s CPU)  14.6 (12.3 s CPU)
//   FullBuild/4/2/0                 9.1               14.9 (12.4 s CPU)
//   FullBuild/4/1/1 (folded)        --                24.8 (7.40 s CPU)
// The brute force's rate itself varies by a few % between its 4-block and
// 64-block measurements (5.8-6.0M vs 5.5M cells/CPU-s).
// The target (20x on the full build, every cell) is not reached:
// 14.6x with every cell sampled; the config's own (folded) build is 24.8x.
// Quiet machine (nothing else running, load average 1.3-1.4), 2026-12-14
// 21:35-21:36 UTC, commit 5eba3ce, the same command: FastVsBrute/1 20.8x
// (113.0M vs 5.43M cells/CPU-s), FastVsBrute/2 20.3x; FullBuild/6/1/0 13.1x
// (14.5 s), 6/2/0 12.8x, 4/1/0 15.1x (12.3 s), 4/2/0 14.9x (6.32 s wall),
// 4/1/1 (folded, the shipped config's default) 25.1x (7.38 s).
//
// Measured 2026-12-14 23:04-23:07 UTC (shared machine, load 2.9-3.3 from
// other builds; CPU-time ratios), the same command, HEAD eb35c18's binary
// then commit 5d307c9's (level-1 nodes in SIMD lanes, fast_sat_lanes.h,
// AVX-512 kernel on this CPU), one after the other:
//                     speedup_cpu  before (eb35c18)    after (5d307c9)
//   FastVsBrute/1 (median of 3)    20.6 (110.2M/s)     57.8 (312.6M vs 5.39M cells/CPU-s)
//   FastVsBrute/2 (median of 3)    19.9                55.4
//   FullBuild/6/1/0                13.2 (14.3 s CPU)   24.8 (7.76 s CPU)
//   FullBuild/6/2/0                12.6                25.7
//   FullBuild/4/1/0                15.1 (12.4 s CPU)   33.3 (5.71 s CPU)
//   FullBuild/4/2/0                15.1                33.4
//   FullBuild/4/1/1 (folded)       25.2 (7.40 s CPU)   46.3 (4.09 s CPU)
// Profile then (perf, 4D symmetry off, one thread): swept bodies ~32 %
// (computed once per build and shared by the two identical robots: ~2.2 s
// CPU for 32^3 cells, 64 sub-boxes x 3 arms each), the lanes SAT ~23 %, 4D
// rasterisation ~10 %, block SATs ~7 %, encoding ~4 %.
// Then commit 2ef585b (swept-body support bounds in AVX-512 lanes too,
// 2.17 -> 1.70 s CPU per robot), 23:20-23:30 UTC, load 2.2-4.0: three runs
// of each binary (HEAD eb35c18's from 23:04 on), medians of speedup_cpu
// (and of CPU s); under this load the brute force's own rate swung
// 3.0-5.7M cells/CPU-s between rows, so single rows are noisy:
//                     before (eb35c18)     after (2ef585b)   after, worst of 3
//   FastVsBrute/1     20.6                 60.0              55.9
//   FastVsBrute/2     19.2                 55.9              55.2
//   FullBuild/6/1/0   13.2 (17.4 s)        27.8 (7.39 s)     27.0
//   FullBuild/6/2/0   12.6 (15.5 s)        23.6 (8.00 s)     22.7
//   FullBuild/4/1/0   14.4 (14.0 s)        33.1 (6.04 s)     26.7
//   FullBuild/4/2/0   13.7 (15.0 s)        37.8 (7.07 s)     31.1
//   FullBuild/4/1/1   25.2 (7.99 s)        53.1 (4.46 s)     43.8
// Every-cell builds pass the 20x in every run. Profile now (4D
// symmetry off, one thread): lanes SAT ~25 %, swept bodies ~28 % (of which
// libm ~8 %, the AVX-512 support bounds ~5 %), 4D rasterisation ~8 %, block
// SATs ~9 %, encoding ~5 %.
#include <benchmark/benchmark.h>
#include <omp.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "builder/build/brute_force.h"
#include "builder/build/build_api.h"
#include "builder/build/robot_cells.h"
#include "builder/build/sampler.h"
#include "builder/build/shard_plan.h"
#include "builder/model/exact_check.h"

namespace ctab {
namespace {

CellConfig Fine(uint32_t grid = 32) {
  Result<CellConfig> c =
      LoadCellConfig(std::string(CTAB_SOURCE_DIR) + "/configs/two_delta_fine.yaml");
  if (!c.ok()) {
    std::fprintf(stderr, "%s\n", c.status().ToString().c_str());
    std::abort();  // a benchmark main: nothing to recover
  }
  CellConfig config = *c;
  config.grid = {grid, grid, grid};
  return config;
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Process CPU seconds (all threads). The machine is shared: wall time
// measures the neighbours too, CPU time measures our work.
double CpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// 64 of the plan's 4096 blocks, drawn with a fixed seed. (A fixed stride
// in Morton order lines up with the code bits and over-samples colliding
// regions: every 64th block held 32 % colliding cells against 18 % overall.)
constexpr uint64_t kSubsetBlocks = 64;
constexpr uint64_t kSubsetSeed = 20261214;

struct Fixture {
  CellConfig config = Fine();
  std::vector<DeltaRobot> robots;
  std::unique_ptr<RobotCells> a, b;
  PairSpace space;
  std::unique_ptr<PairSampler> sampler;
  int level = 0;
  std::vector<uint64_t> subset;
  double precompute_s = 0;

  Fixture() {
    for (const RobotConfig& r : config.robots) robots.emplace_back(r);
    const double t0 = Now();
    a = std::make_unique<RobotCells>(RobotCells::Compute(robots[0], config.grid, {}, 2));
    b = std::make_unique<RobotCells>(RobotCells::Compute(robots[1], config.grid, {}, 2));
    precompute_s = Now() - t0;
    space = MakePairSpace(0, 1, Layout::k6D, {}, false, config.grid);
    sampler = std::make_unique<PairSampler>(space, *a, *b);
    level = BlockLevel(space.key);
    const uint64_t blocks = uint64_t{1} << (space.key.total_bits() - space.key.span_bits(level));
    std::mt19937_64 rng(kSubsetSeed);
    std::set<uint64_t> picked;
    while (picked.size() < std::min(kSubsetBlocks, blocks)) picked.insert(rng() % blocks);
    for (uint64_t k : picked) subset.push_back(k << space.key.span_bits(level));
  }
  static Fixture& Get() {
    static Fixture f;
    return f;
  }
};

void BM_FastVsBrute(benchmark::State& state) {
  Fixture& f = Fixture::Get();
  const int threads = static_cast<int>(state.range(0));
  const int64_t n = static_cast<int64_t>(f.subset.size());
  const double cells =
      static_cast<double>(n) * static_cast<double>(uint64_t{1} << f.space.key.span_bits(f.level));
  double fast_s = 0, brute_s = 0, fast_cpu = 0, brute_cpu = 0;
  uint64_t fast_colliding = 0, brute_colliding = 0;
  for (auto _ : state) {
    double t0 = Now(), c0 = CpuNow();
    std::vector<uint64_t> counts(n, 0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int64_t i = 0; i < n; ++i) {
      NodeList out(1);
      f.sampler->SampleNode(f.subset[i], f.level, &out);
      for (size_t k = 0; k < out.size(); ++k)
        counts[i] += uint64_t{1} << f.space.key.span_bits(out.levels[k]);
    }
    fast_s = Now() - t0;
    fast_cpu = CpuNow() - c0;
    fast_colliding = 0;
    for (uint64_t c : counts) fast_colliding += c;
    t0 = Now();
    c0 = CpuNow();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int64_t i = 0; i < n; ++i) {
      counts[i] = BruteForceCountInNode(f.space, *f.a, *f.b, f.subset[i], f.level);
    }
    brute_s = Now() - t0;
    brute_cpu = CpuNow() - c0;
    brute_colliding = 0;
    for (uint64_t c : counts) brute_colliding += c;
    state.SetIterationTime(fast_s);
  }
  if (fast_colliding != brute_colliding) state.SkipWithError("fast and brute force disagree");
  const double full = static_cast<double>(uint64_t{1} << f.space.key.total_bits());
  state.counters["fast_cells_per_s"] = cells / fast_s;
  state.counters["brute_cells_per_s"] = cells / brute_s;
  state.counters["speedup"] = brute_s / fast_s;
  state.counters["fast_cpu_cells_per_s"] = cells / fast_cpu;
  state.counters["brute_cpu_cells_per_s"] = cells / brute_cpu;
  state.counters["speedup_cpu"] = brute_cpu / fast_cpu;
  state.counters["brute_full_est_s"] = brute_s * full / cells;
  state.counters["subset_colliding_share"] = static_cast<double>(brute_colliding) / cells;
  state.counters["precompute_s"] = f.precompute_s;
}
BENCHMARK(BM_FastVsBrute)
    ->Arg(1)
    ->Arg(2)
    ->UseManualTime()
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(false)
    ->Unit(benchmark::kSecond);

void BM_FullBuild(benchmark::State& state) {
  const CellConfig config = Fine();
  BuildOptions o;
  o.table.layout = static_cast<Layout>(state.range(0));
  // Off: every cell sampled, comparable with brute force cell for cell.
  o.table.symmetry = state.range(2) != 0 ? SymmetryMode::kAuto : SymmetryMode::kOff;
  o.threads = static_cast<int>(state.range(1));
  // The reference's rate on 4 blocks of the subset, in this run: its cost
  // per cell does not depend on the cell (every body pair, no culling), so
  // it extrapolates to the whole cell.
  Fixture& f = Fixture::Get();
  double brute_rate = 0;
  {
    const double c0 = CpuNow();
    for (int i = 0; i < 4; ++i)
      (void)BruteForceCountInNode(f.space, *f.a, *f.b, f.subset[i], f.level);
    brute_rate =
        4.0 * static_cast<double>(uint64_t{1} << f.space.key.span_bits(f.level)) / (CpuNow() - c0);
  }
  uint64_t nodes = 0, colliding = 0;
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = CpuNow();
    Result<TableContent> t = BuildTable(config, o);
    cpu = CpuNow() - c0;
    if (!t.ok()) {
      state.SkipWithError(t.status().ToString().c_str());
      return;
    }
    nodes = t->pairs[0].codes.size();
    colliding = t->pairs[0].colliding_cells;
  }
  const double cells = std::pow(32.0, 6);
  state.counters["cells_per_s"] =
      benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["cells_per_cpu_s"] = cells / cpu;
  state.counters["brute_cells_per_cpu_s"] = brute_rate;
  state.counters["speedup_cpu"] = cells / brute_rate / cpu;
  state.counters["stored_nodes"] = static_cast<double>(nodes);
  state.counters["colliding_cells"] = static_cast<double>(colliding);
}
BENCHMARK(BM_FullBuild)
    ->Args({6, 1, 0})
    ->Args({6, 2, 0})
    ->Args({4, 1, 0})
    ->Args({4, 2, 0})
    ->Args({4, 1, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Runs one 4D build of `grid` in a fresh child process (this binary,
// re-executed with --peak-rss-child=GRID: a forked copy of a process that
// already ran OpenMP would hang in libgomp) and returns its peak RSS in MB
// and stored node count, which the child prints on stdout.
std::pair<double, uint64_t> ChildPeakRss(uint32_t grid) {
  const std::string cmd =
      "/proc/" + std::to_string(getpid()) + "/exe --peak-rss-child=" + std::to_string(grid);
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, 0};
  double mb = -1;
  unsigned long long nodes = 0;
  if (std::fscanf(p, "%lf %llu", &mb, &nodes) != 2) mb = -1;
  pclose(p);
  return {mb, nodes};
}

int PeakRssChild(uint32_t grid) {
  BuildOptions o;
  o.table.layout = Layout::k4D;
  o.threads = 2;
  Result<TableContent> t = BuildTable(Fine(grid), o);
  if (!t.ok()) return 1;
  uint64_t nodes = 0;
  for (const PairTable& pt : t->pairs) nodes += pt.codes.size();
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  std::printf("%f %llu\n", static_cast<double>(u.ru_maxrss) / 1024.0,  // KiB on Linux
              static_cast<unsigned long long>(nodes));
  return 0;
}

void BM_PeakRss(benchmark::State& state) {
  std::pair<double, uint64_t> r16, r32;
  for (auto _ : state) {
    r16 = ChildPeakRss(16);
    r32 = ChildPeakRss(32);
  }
  state.counters["rss16_MB"] = r16.first;
  state.counters["rss32_MB"] = r32.first;
  state.counters["nodes16"] = static_cast<double>(r16.second);
  state.counters["nodes32"] = static_cast<double>(r32.second);
  state.counters["cells_ratio"] = 64;  // (32/16)^6
}
BENCHMARK(BM_PeakRss)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace ctab

int main(int argc, char** argv) {
  const std::string flag = "--peak-rss-child=";
  if (argc == 2 && std::string(argv[1]).rfind(flag, 0) == 0) {
    return ctab::PeakRssChild(
        static_cast<uint32_t>(std::stoul(std::string(argv[1]).substr(flag.size()))));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
