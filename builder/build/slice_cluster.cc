// Slice clustering: candidate pairs (sparse S * S^T or all-pairs popcount),
// then a deterministic greedy pass that keeps the invariant exactly.
//
// Why CXSparse (cs_di_multiply) for S * S^T: the product of a 0/1 incidence
// matrix with its transpose is the one operation we need, and CXSparse does
// it in one re-entrant call with no global state or workspace object (CHOLMOD
// needs a cholmod_common per thread and its cholmod_aat would do the same
// Gustavson product; GraphBLAS could mask the upper triangle but brings its
// own thread pool and a much larger API). Its doubles hold the overlap counts
// exactly (counts <= rows * cols <= 2^20 << 2^53). We multiply S by column
// blocks of S^T so the n x n product never exists at once: memory stays
// bounded by the densest block, whatever the slice count.
#include "builder/build/slice_cluster.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <numeric>

// cs.h declares its own extern "C" block for C++.
#include <suitesparse/cs.h>

namespace ctab {
namespace {

using PairList = std::vector<std::pair<uint32_t, uint32_t>>;

uint32_t Popcount(const uint64_t* w, uint32_t words) {
  uint32_t c = 0;
  for (uint32_t k = 0; k < words; ++k) c += static_cast<uint32_t>(std::popcount(w[k]));
  return c;
}

uint32_t XorCount(const uint64_t* a, const uint64_t* b, uint32_t words) {
  uint32_t c = 0;
  for (uint32_t k = 0; k < words; ++k) c += static_cast<uint32_t>(std::popcount(a[k] ^ b[k]));
  return c;
}

std::vector<uint32_t> Popcounts(const SliceSet& s) {
  const uint32_t w = s.words_per_slice(), n = s.size();
  std::vector<uint32_t> pc(n);
  for (uint32_t i = 0; i < n; ++i) pc[i] = Popcount(&s.words[size_t{i} * w], w);
  return pc;
}

// Slice indices sorted by (popcount, index): |A xor B| >= ||A| - |B||, so a
// slice's possible partners form a window in this order.
std::vector<uint32_t> ByPopcount(const std::vector<uint32_t>& pc) {
  std::vector<uint32_t> order(pc.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t x, uint32_t y) { return pc[x] < pc[y]; });
  return order;
}

void SortUnique(PairList* pairs) {
  std::sort(pairs->begin(), pairs->end());
  pairs->erase(std::unique(pairs->begin(), pairs->end()), pairs->end());
}

// All pairs within the popcount window, checked by popcount of the XOR.
PairList AllPairsCandidates(const SliceSet& s, uint32_t t) {
  const uint32_t w = s.words_per_slice();
  const std::vector<uint32_t> pc = Popcounts(s);
  const std::vector<uint32_t> order = ByPopcount(pc);
  PairList out;
  for (size_t x = 0; x < order.size(); ++x) {
    const uint32_t i = order[x];
    for (size_t y = x + 1; y < order.size() && pc[order[y]] - pc[i] <= t; ++y) {
      const uint32_t j = order[y];
      if (XorCount(&s.words[size_t{i} * w], &s.words[size_t{j} * w], w) <= t) {
        out.emplace_back(std::min(i, j), std::max(i, j));
      }
    }
  }
  SortUnique(&out);
  return out;
}

// Columns of S^T per block of the product: the block's product has at most
// n * kBlockColumns entries (a few MB for n in the tens of thousands).
constexpr uint32_t kBlockColumns = 64;

PairList SparseCandidates(const SliceSet& s, uint32_t t) {
  const uint32_t w = s.words_per_slice(), n = s.size();
  const uint32_t cells = s.rows * s.cols;
  const std::vector<uint32_t> pc = Popcounts(s);
  PairList out;
  // S^T in compressed columns: column j = the cells of slice j, ascending.
  std::vector<int> st_p(n + 1, 0);
  std::vector<int> st_i;
  for (uint32_t j = 0; j < n; ++j) {
    const uint64_t* sw = &s.words[size_t{j} * w];
    for (uint32_t k = 0; k < w; ++k) {
      for (uint64_t bits = sw[k]; bits != 0; bits &= bits - 1) {
        st_i.push_back(static_cast<int>(k * 64 + std::countr_zero(bits)));
      }
    }
    st_p[j + 1] = static_cast<int>(st_i.size());
  }
  std::vector<double> st_x(st_i.size(), 1.0);
  cs_di st{};
  st.nzmax = static_cast<int>(std::max<size_t>(st_i.size(), 1));
  st.m = static_cast<int>(cells);
  st.n = static_cast<int>(n);
  st.p = st_p.data();
  st.i = st_i.empty() ? nullptr : st_i.data();
  st.x = st_x.empty() ? nullptr : st_x.data();
  st.nz = -1;
  if (!st_i.empty()) {
    cs_di* sm = cs_di_transpose(&st, 1);  // S: slices x cells
    if (sm != nullptr) {
      for (uint32_t j0 = 0; j0 < n; j0 += kBlockColumns) {
        const uint32_t j1 = std::min(n, j0 + kBlockColumns);
        cs_di block = st;  // a view of columns [j0, j1) of S^T
        block.n = static_cast<int>(j1 - j0);
        block.p = st_p.data() + j0;
        cs_di* c = cs_di_multiply(sm, &block);  // |A and B| for B in the block
        if (c == nullptr) continue;             // out of memory: small-slice pass below still runs
        for (uint32_t jj = 0; jj < j1 - j0; ++jj) {
          const uint32_t j = j0 + jj;
          for (int q = c->p[jj]; q < c->p[jj + 1]; ++q) {
            const uint32_t i = static_cast<uint32_t>(c->i[q]);
            if (i >= j) continue;
            const int64_t both = static_cast<int64_t>(c->x[q] + 0.5);
            const int64_t x = int64_t{pc[i]} + pc[j] - 2 * both;
            if (x <= int64_t{t}) out.emplace_back(i, j);
          }
        }
        cs_di_spfree(c);
      }
      cs_di_spfree(sm);
    }
  }
  // Pairs that share no cell are absent from S * S^T; they qualify iff
  // |A| + |B| <= t, so both are "small" (popcount <= t): check those directly.
  std::vector<uint32_t> small;
  for (uint32_t i = 0; i < n; ++i) {
    if (pc[i] <= t) small.push_back(i);
  }
  for (size_t x = 0; x < small.size(); ++x) {
    for (size_t y = x + 1; y < small.size(); ++y) {
      const uint32_t i = small[x], j = small[y];
      if (pc[i] + pc[j] > t) continue;
      if (XorCount(&s.words[size_t{i} * w], &s.words[size_t{j} * w], w) <= t) {
        out.emplace_back(i, j);
      }
    }
  }
  SortUnique(&out);
  return out;
}

}  // namespace

// kAuto's cost model. The sparse product costs sum_k c_k^2 multiply-adds
// (c_k = slices containing cell k, Gustavson's algorithm touches every pair
// sharing a cell once per shared cell); all-pairs costs one W-word XOR
// popcount per pair inside the popcount window. kSparseFlopCost is the
// measured ratio of one sparse multiply-add (with its scatter and the final
// scan) to one 64-bit XOR+popcount word; see tests/bench/cluster_bench.cc.
constexpr double kSparseFlopCost = 4.0;

ClusterMethod ChooseClusterMethod(const SliceSet& slices, uint32_t threshold) {
  const uint32_t w = slices.words_per_slice(), n = slices.size();
  if (n < 2 || w == 0) return ClusterMethod::kAllPairs;
  const std::vector<uint32_t> pc = Popcounts(slices);
  const std::vector<uint32_t> order = ByPopcount(pc);
  double window_pairs = 0;
  for (size_t x = 0, y = 0; x < order.size(); ++x) {
    if (y < x + 1) y = x + 1;
    while (y < order.size() && pc[order[y]] - pc[order[x]] <= threshold) ++y;
    window_pairs += static_cast<double>(y - x - 1);
  }
  std::vector<uint64_t> per_cell(size_t{slices.rows} * slices.cols, 0);
  for (uint32_t j = 0; j < n; ++j) {
    const uint64_t* sw = &slices.words[size_t{j} * w];
    for (uint32_t k = 0; k < w; ++k) {
      for (uint64_t bits = sw[k]; bits != 0; bits &= bits - 1) {
        ++per_cell[k * 64 + std::countr_zero(bits)];
      }
    }
  }
  double flops = 0;
  for (uint64_t c : per_cell) flops += static_cast<double>(c) * static_cast<double>(c);
  const double sparse_cost = kSparseFlopCost * flops;
  const double all_pairs_cost = window_pairs * w;
  return sparse_cost < all_pairs_cost ? ClusterMethod::kSparse : ClusterMethod::kAllPairs;
}

std::vector<std::pair<uint32_t, uint32_t>> CandidatePairs(const SliceSet& slices,
                                                         uint32_t threshold,
                                                         ClusterMethod method) {
  if (slices.size() < 2 || threshold == 0) return {};
  if (method == ClusterMethod::kAuto) method = ChooseClusterMethod(slices, threshold);
  return method == ClusterMethod::kSparse ? SparseCandidates(slices, threshold)
                                          : AllPairsCandidates(slices, threshold);
}

// The greedy pass. Seeds are taken in order of popcount descending (then
// index): a large slice is the likeliest union of its smaller neighbours, so
// starting there adds the fewest cells. Each seed tries its unassigned
// candidate partners in order of (distance to the seed, index). A partner m
// joins only if the new union U = rep | m keeps |U| - |x| <= t for every
// member x, checked exactly: |U| grows monotonically and the binding member
// is the one with the fewest cells, so tracking that minimum is exact.
// Everything depends only on the slice bits and the candidate list, which
// both methods produce identically, so the output is method-independent.
SliceClustering ClusterSlices(const SliceSet& slices, uint32_t threshold, ClusterMethod method) {
  SliceClustering out;
  const uint32_t w = slices.words_per_slice(), n = slices.size();
  out.method_used = method == ClusterMethod::kAuto
                        ? (threshold == 0 ? ClusterMethod::kAllPairs
                                          : ChooseClusterMethod(slices, threshold))
                        : method;
  if (threshold == 0 || n < 2) {
    out.cluster_of.resize(n);
    std::iota(out.cluster_of.begin(), out.cluster_of.end(), 0u);
    out.words = slices.words;
    return out;
  }
  const PairList pairs = CandidatePairs(slices, threshold, out.method_used);
  const std::vector<uint32_t> pc = Popcounts(slices);

  // Adjacency in CSR form with each slice's partners sorted by (distance, index).
  std::vector<uint32_t> adj_p(n + 1, 0);
  for (const auto& [i, j] : pairs) {
    ++adj_p[i + 1];
    ++adj_p[j + 1];
  }
  for (uint32_t i = 0; i < n; ++i) adj_p[i + 1] += adj_p[i];
  std::vector<std::pair<uint32_t, uint32_t>> adj(adj_p[n]);  // (distance, partner)
  std::vector<uint32_t> fill(adj_p.begin(), adj_p.end() - 1);
  for (const auto& [i, j] : pairs) {
    const uint32_t d = XorCount(&slices.words[size_t{i} * w], &slices.words[size_t{j} * w], w);
    adj[fill[i]++] = {d, j};
    adj[fill[j]++] = {d, i};
  }
  for (uint32_t i = 0; i < n; ++i) std::sort(adj.begin() + adj_p[i], adj.begin() + adj_p[i + 1]);

  std::vector<uint32_t> seeds(n);
  std::iota(seeds.begin(), seeds.end(), 0u);
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](uint32_t x, uint32_t y) { return pc[x] > pc[y]; });

  constexpr uint32_t kUnassigned = ~0u;
  std::vector<uint32_t> cluster(n, kUnassigned);
  std::vector<std::vector<uint64_t>> reps;
  std::vector<uint64_t> trial(w);
  for (uint32_t seed : seeds) {
    if (cluster[seed] != kUnassigned) continue;
    const uint32_t id = static_cast<uint32_t>(reps.size());
    std::vector<uint64_t> rep(slices.words.begin() + size_t{seed} * w,
                              slices.words.begin() + size_t{seed + 1} * w);
    uint32_t min_member = pc[seed];
    cluster[seed] = id;
    for (uint32_t q = adj_p[seed]; q < adj_p[seed + 1]; ++q) {
      const uint32_t m = adj[q].second;
      if (cluster[m] != kUnassigned) continue;
      const uint64_t* mw = &slices.words[size_t{m} * w];
      for (uint32_t k = 0; k < w; ++k) trial[k] = rep[k] | mw[k];
      const uint32_t u = Popcount(trial.data(), w);
      if (u - std::min(min_member, pc[m]) > threshold) continue;
      rep.swap(trial);
      min_member = std::min(min_member, pc[m]);
      cluster[m] = id;
    }
    reps.push_back(std::move(rep));
  }

  // Renumber clusters by their smallest member index.
  std::vector<uint32_t> renum(reps.size(), kUnassigned);
  uint32_t next = 0;
  for (uint32_t s = 0; s < n; ++s) {
    if (renum[cluster[s]] == kUnassigned) renum[cluster[s]] = next++;
  }
  out.words.assign(size_t{next} * w, 0);
  for (uint32_t c = 0; c < reps.size(); ++c) {
    std::copy(reps[c].begin(), reps[c].end(), out.words.begin() + size_t{renum[c]} * w);
  }
  out.cluster_of.resize(n);
  std::vector<uint32_t> rep_pc(next);
  for (uint32_t c = 0; c < next; ++c) rep_pc[c] = Popcount(&out.words[size_t{c} * w], w);
  for (uint32_t s = 0; s < n; ++s) {
    out.cluster_of[s] = renum[cluster[s]];
    const uint64_t uses = s < slices.uses.size() ? slices.uses[s] : 1;
    out.added_cells += uses * (rep_pc[out.cluster_of[s]] - pc[s]);
  }
  return out;
}

}  // namespace ctab
