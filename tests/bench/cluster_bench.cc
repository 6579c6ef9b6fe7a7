// Benchmarks of the layout stage: candidate pairs by CXSparse S * S^T vs
// all-pairs popcount, and the whole ClusterSlices (kAuto, sparse,
// all-pairs), on the real t = 0 slice sets (zz' and yy') of a 4D build of
// CTAB_BENCH_CONFIG (default configs/two_delta_fine.yaml) and on a
// synthetic sparse set.
// Run: make bench (ci/bench), or build/tests/bench/cluster_bench
// --benchmark_filter=...
// Invariant: fixed inputs (the real sets are built once and cached in
// $TMPDIR/ctab_cluster_bench_<cell>_<split>.bin, the synthetic set comes
// from a fixed seed), so every method and rerun times the same slices.
// History and figures: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "builder/shard/build_api.h"
#include "builder/encode/slice_cluster.h"
#include "builder/config/cell_config.h"

namespace ctab {
namespace {

std::string ConfigPath() {
  const char* e = std::getenv("CTAB_BENCH_CONFIG");
  return e != nullptr ? e : std::string(CTAB_SOURCE_DIR) + "/configs/two_delta_fine.yaml";
}

bool Load(const std::string& path, SliceSet* s) {
  std::ifstream f(path, std::ios::binary);
  uint64_t n = 0, w = 0;
  if (!f.read(reinterpret_cast<char*>(&s->rows), 4) ||
      !f.read(reinterpret_cast<char*>(&s->cols), 4) || !f.read(reinterpret_cast<char*>(&n), 8) ||
      !f.read(reinterpret_cast<char*>(&w), 8)) {
    return false;
  }
  s->words.resize(w);
  s->uses.resize(n);
  return static_cast<bool>(f.read(reinterpret_cast<char*>(s->words.data()), 8 * w) &&
                           f.read(reinterpret_cast<char*>(s->uses.data()), 8 * n));
}

void Save(const std::string& path, const SliceSet& s) {
  std::ofstream f(path, std::ios::binary);
  const uint64_t n = s.uses.size(), w = s.words.size();
  f.write(reinterpret_cast<const char*>(&s.rows), 4);
  f.write(reinterpret_cast<const char*>(&s.cols), 4);
  f.write(reinterpret_cast<const char*>(&n), 8);
  f.write(reinterpret_cast<const char*>(&w), 8);
  f.write(reinterpret_cast<const char*>(s.words.data()), static_cast<std::streamsize>(8 * w));
  f.write(reinterpret_cast<const char*>(s.uses.data()), static_cast<std::streamsize>(8 * n));
}

// Large, sparsely filled slices (256 x 256 cells, blobs of ~20-80 cells,
// near-copies): where the sparse product should win (W = 1024 words).
SliceSet SyntheticSparse() {
  SliceSet s;
  s.rows = s.cols = 256;
  const uint32_t w = s.words_per_slice();
  uint64_t state = 12345;
  auto rnd = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state >> 33;
  };
  for (uint32_t b = 0; b < 1000; ++b) {
    std::vector<uint64_t> v(w, 0);
    const uint32_t r0 = rnd() % 250, c0 = rnd() % 250, h = 3 + rnd() % 5, l = 3 + rnd() % 8;
    for (uint32_t r = r0; r < std::min(256u, r0 + h); ++r) {
      for (uint32_t c = c0; c < std::min(256u, c0 + l); ++c)
        v[(r * 256 + c) / 64] |= 1ull << ((r * 256 + c) % 64);
    }
    for (int k = 0; k < 5; ++k) {
      std::vector<uint64_t> m = v;
      const uint32_t bit = ((r0 + rnd() % h) * 256 + c0 + rnd() % (l + 1)) % (256 * 256);
      m[bit / 64] ^= 1ull << (bit % 64);
      s.words.insert(s.words.end(), m.begin(), m.end());
      s.uses.push_back(1);
    }
  }
  return s;  // near-copies may repeat; harmless for timing
}

// split 0: zz', 1: yy', 2: synthetic sparse.
const SliceSet& Slices(int split) {
  static std::map<int, SliceSet> cache;
  auto it = cache.find(split);
  if (it != cache.end()) return it->second;
  SliceSet& s = cache[split];
  if (split == 2) return s = SyntheticSparse();
  Result<CellConfig> config = LoadCellConfig(ConfigPath());
  if (!config.ok()) {
    std::fprintf(stderr, "cluster_bench: %s\n", config.status().ToString().c_str());
    return s;
  }
  const char* tmp = std::getenv("TMPDIR");
  const std::string path = std::string(tmp != nullptr ? tmp : "/tmp") + "/ctab_cluster_bench_" +
                           config.value().cell + (split == 0 ? "_zz" : "_yy") + ".bin";
  if (Load(path, &s)) return s;
  BuildOptions options;
  options.table = config.value().table;
  options.table.layout = Layout::k4D;
  options.table.split = split == 0 ? std::vector<int>{2, 5} : std::vector<int>{1, 4};
  options.table.threshold = 0;
  Result<TableContent> t = BuildTable(config.value(), options);
  if (!t.ok() || t.value().pairs.empty()) {
    std::fprintf(stderr, "cluster_bench: build failed: %s\n", t.status().ToString().c_str());
    return s;
  }
  const PairTable& p = t.value().pairs[0];
  s.rows = p.slice_rows;
  s.cols = p.slice_cols;
  s.words = p.slice_words;
  s.uses.assign(p.slice_count(), 0);
  for (uint32_t id : p.slice_of_node) ++s.uses[id];
  Save(path, s);
  return s;
}

void Label(benchmark::State& state, const SliceSet& s) {
  state.counters["slices"] = s.size();
  state.counters["cells"] = s.rows * s.cols;
}

void BM_Candidates(benchmark::State& state, ClusterMethod method) {
  const SliceSet& s = Slices(static_cast<int>(state.range(0)));
  const uint32_t t = static_cast<uint32_t>(state.range(1));
  size_t pairs = 0;
  for (auto _ : state) {
    auto c = CandidatePairs(s, t, method);
    pairs = c.size();
    benchmark::DoNotOptimize(c.data());
  }
  Label(state, s);
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["auto_picks_sparse"] = ChooseClusterMethod(s, t) == ClusterMethod::kSparse;
}

void BM_CandidatesSparse(benchmark::State& state) { BM_Candidates(state, ClusterMethod::kSparse); }
void BM_CandidatesAllPairs(benchmark::State& state) {
  BM_Candidates(state, ClusterMethod::kAllPairs);
}

void BM_Cluster(benchmark::State& state, ClusterMethod method) {
  const SliceSet& s = Slices(static_cast<int>(state.range(0)));
  const uint32_t t = static_cast<uint32_t>(state.range(1));
  SliceClustering c;
  for (auto _ : state) {
    c = ClusterSlices(s, t, method);
    benchmark::DoNotOptimize(c.words.data());
  }
  Label(state, s);
  state.counters["clusters"] =
      static_cast<double>(c.words.size() / std::max<uint32_t>(1, s.words_per_slice()));
  state.counters["added_cells"] = static_cast<double>(c.added_cells);
  state.counters["sparse"] = c.method_used == ClusterMethod::kSparse;
}

void BM_ClusterAuto(benchmark::State& state) { BM_Cluster(state, ClusterMethod::kAuto); }
void BM_ClusterSparse(benchmark::State& state) { BM_Cluster(state, ClusterMethod::kSparse); }
void BM_ClusterAllPairs(benchmark::State& state) { BM_Cluster(state, ClusterMethod::kAllPairs); }

// Real sets (0, 1): candidate enumeration and the sparse clustering are
// output-bound (almost every pair within the popcount window qualifies at
// large t, ~1e10 pairs on two_delta_fine), so they run at small t only; the
// default (kAuto) and all-pairs clustering run at every t of the report.
// Set 2 (synthetic, 65536-cell slices) up to t = 25.
void SmallT(benchmark::internal::Benchmark* b) {
  for (int split : {0, 1}) {
    for (int t : {5, 10}) b->Args({split, t});
  }
  for (int t : {5, 10, 25}) b->Args({2, t});
  b->Unit(benchmark::kMillisecond);
}

void AllT(benchmark::internal::Benchmark* b) {
  for (int split : {0, 1}) {
    for (int t : {5, 10, 25, 50, 100, 150}) b->Args({split, t});
  }
  for (int t : {5, 10, 25}) b->Args({2, t});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_CandidatesSparse)->Apply(SmallT);
BENCHMARK(BM_CandidatesAllPairs)->Apply(SmallT);
BENCHMARK(BM_ClusterAuto)->Apply(AllT);
BENCHMARK(BM_ClusterSparse)->Apply(SmallT);
BENCHMARK(BM_ClusterAllPairs)->Apply(AllT);

}  // namespace
}  // namespace ctab

BENCHMARK_MAIN();
