// Benchmarks of the layout stage: candidate pairs by CXSparse S * S^T vs
// all-pairs popcount, and the whole ClusterSlices, on real slice sets.
//
// The slice sets are the distinct t = 0 slices of a 4D build (zz' and yy')
// of CTAB_BENCH_CONFIG (default configs/two_delta_fine.yaml), built once
// through BuildTable and cached in $TMPDIR/ctab_cluster_bench_<cell>_<split>.bin
// so reruns skip the build. Run:
//   build/tests/bench/cluster_bench --benchmark_filter=...
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "builder/build/build_api.h"
#include "builder/build/slice_cluster.h"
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
  if (!f.read(reinterpret_cast<char*>(&s->rows), 4) || !f.read(reinterpret_cast<char*>(&s->cols), 4) ||
      !f.read(reinterpret_cast<char*>(&n), 8) || !f.read(reinterpret_cast<char*>(&w), 8)) {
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

// split 0: zz', 1: yy'.
const SliceSet& Slices(int split) {
  static std::map<int, SliceSet> cache;
  auto it = cache.find(split);
  if (it != cache.end()) return it->second;
  SliceSet& s = cache[split];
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
void BM_CandidatesAllPairs(benchmark::State& state) { BM_Candidates(state, ClusterMethod::kAllPairs); }

void BM_Cluster(benchmark::State& state) {
  const SliceSet& s = Slices(static_cast<int>(state.range(0)));
  const uint32_t t = static_cast<uint32_t>(state.range(1));
  SliceClustering c;
  for (auto _ : state) {
    c = ClusterSlices(s, t, ClusterMethod::kAuto);
    benchmark::DoNotOptimize(c.words.data());
  }
  Label(state, s);
  state.counters["clusters"] = static_cast<double>(c.words.size() / std::max<uint32_t>(1, s.words_per_slice()));
  state.counters["added_cells"] = static_cast<double>(c.added_cells);
  state.counters["sparse"] = c.method_used == ClusterMethod::kSparse;
}

void Args(benchmark::internal::Benchmark* b) {
  for (int split : {0, 1}) {
    for (int t : {5, 10, 25, 50, 150}) b->Args({split, t});
  }
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_CandidatesSparse)->Apply(Args);
BENCHMARK(BM_CandidatesAllPairs)->Apply(Args);
BENCHMARK(BM_Cluster)->Apply(Args);

}  // namespace
}  // namespace ctab

BENCHMARK_MAIN();
