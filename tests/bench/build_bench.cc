// Build throughput of the sampler on two_delta_fine (32 cells per robot
// axis, 1.07e9 6D cells per pair) against the brute-force reference in the
// same run: BM_FastVsBrute/T (both on a fixed 1/64 subset of the blocks, T
// threads), BM_FullBuild/L/T/F (the whole build: layout L, T threads,
// symmetry folding F) and BM_PeakRss (a 4D build's peak RSS, 16 vs 32 per
// axis, in a child process).
// Run: make bench (ci/bench), or nice build/tests/bench/build_bench
// --benchmark_filter='FastVsBrute|FullBuild'. Read the CPU-time counters
// (speedup_cpu): the machine is shared and wall time includes its load.
// Invariant: the fast sampler and the brute force must count the same
// colliding cells on the subset (the benchmark fails otherwise), and every
// speedup is against the brute force's rate measured in the same run.
// History and figures: docs/benchmarks.md.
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

#include "builder/sample/brute_force.h"
#include "builder/shard/build_api.h"
#include "builder/sample/robot_cells.h"
#include "builder/sample/sampler.h"
#include "builder/shard/shard_plan.h"
#include "common/model/exact_check.h"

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
