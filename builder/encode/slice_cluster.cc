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
#include "builder/encode/slice_cluster.h"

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

// Slices are renumbered by (popcount, index). A block of columns [j0, j1) of
// S^T (in that order) is multiplied only by the rows [lo, j1) of S whose
// popcount is within t of the block's smallest: |A xor B| >= ||A| - |B||
// rules out every other row, and rows >= j1 would give pairs (i > j) that
// another block yields. The window's S is the transpose of a column view
// of S^T, so no n x n product is ever formed.
PairList SparseCandidates(const SliceSet& s, uint32_t t) {
  const uint32_t w = s.words_per_slice(), n = s.size();
  const uint32_t cells = s.rows * s.cols;
  const std::vector<uint32_t> pc = Popcounts(s);
  const std::vector<uint32_t> order = ByPopcount(pc);  // sorted position -> slice
  PairList out;
  // S^T in compressed columns, column q = the cells of slice order[q], ascending.
  std::vector<int> st_p(n + 1, 0);
  std::vector<int> st_i;
  for (uint32_t q = 0; q < n; ++q) {
    const uint64_t* sw = &s.words[size_t{order[q]} * w];
    for (uint32_t k = 0; k < w; ++k) {
      for (uint64_t bits = sw[k]; bits != 0; bits &= bits - 1) {
        st_i.push_back(static_cast<int>(k * 64 + std::countr_zero(bits)));
      }
    }
    st_p[q + 1] = static_cast<int>(st_i.size());
  }
  std::vector<double> st_x(st_i.size(), 1.0);
  cs_di st{};
  st.nzmax = static_cast<int>(std::max<size_t>(st_i.size(), 1));
  st.m = static_cast<int>(cells);
  st.n = static_cast<int>(n);
  st.p = st_p.data();
  st.i = st_i.data();
  st.x = st_x.data();
  st.nz = -1;
  uint32_t lo = 0;
  for (uint32_t j0 = 0; j0 < n && !st_i.empty(); j0 += kBlockColumns) {
    const uint32_t j1 = std::min(n, j0 + kBlockColumns);
    while (pc[order[lo]] + t < pc[order[j0]]) ++lo;
    cs_di rows = st;  // columns [lo, j1) of S^T
    rows.n = static_cast<int>(j1 - lo);
    rows.p = st_p.data() + lo;
    cs_di block = st;  // columns [j0, j1) of S^T
    block.n = static_cast<int>(j1 - j0);
    block.p = st_p.data() + j0;
    if (st_p[j1] == st_p[j0] || st_p[j1] == st_p[lo]) continue;  // all empty
    // cs_di_transpose needs p[0] == 0 and reads i/x from p[0]: rebase the view.
    std::vector<int> rp(rows.n + 1);
    for (int q = 0; q <= rows.n; ++q) rp[q] = st_p[lo + q] - st_p[lo];
    rows.p = rp.data();
    rows.i = st_i.data() + st_p[lo];
    rows.x = st_x.data() + st_p[lo];
    rows.nzmax = std::max(1, rp[rows.n]);
    cs_di* sm = cs_di_transpose(&rows, 1);  // S restricted to the window: (j1-lo) x cells
    if (sm == nullptr) continue;
    cs_di* c = cs_di_multiply(sm, &block);  // (j1-lo) x (j1-j0): |A and B|
    cs_di_spfree(sm);
    if (c == nullptr) continue;  // out of memory: small-slice pass below still runs
    for (uint32_t jj = 0; jj < j1 - j0; ++jj) {
      const uint32_t qj = j0 + jj;
      for (int e = c->p[jj]; e < c->p[jj + 1]; ++e) {
        const uint32_t qi = lo + static_cast<uint32_t>(c->i[e]);
        if (qi >= qj) continue;
        const uint32_t i = order[qi], j = order[qj];
        const int64_t both = static_cast<int64_t>(c->x[e] + 0.5);
        const int64_t x = int64_t{pc[i]} + pc[j] - 2 * both;
        if (x <= int64_t{t}) out.emplace_back(std::min(i, j), std::max(i, j));
      }
    }
    cs_di_spfree(c);
  }
  // Pairs that share no cell are absent from S * S^T; they qualify iff
  // |A| + |B| <= t. Any pair with |A| + |B| <= t qualifies whatever its
  // overlap (|A xor B| <= |A| + |B|), so emit those without looking at bits.
  for (uint32_t x = 0; x < n && pc[order[x]] <= t; ++x) {
    for (uint32_t y = x + 1; y < n && pc[order[x]] + pc[order[y]] <= t; ++y) {
      out.emplace_back(std::min(order[x], order[y]), std::max(order[x], order[y]));
    }
  }
  SortUnique(&out);
  return out;
}

}  // namespace

// kAuto's cost model, per pair of slices inside the popcount window (the
// only pairs either method looks at). The windowed sparse product costs
// about |A and B| <= min(|A|, |B|) multiply-adds per pair (Gustavson's
// algorithm touches a pair once per shared cell), plus building the
// adjacency of every candidate; the all-pairs scan costs one XOR+popcount
// per 64-bit word, W per pair, and only for seeds, not all pairs. So the
// sparse path wins only when slices are large and sparsely filled (W big,
// popcounts small). kSparseFlopCost is the cost of one sparse multiply-add
// in units of one word of XOR+popcount. cluster_bench.cc measured: the
// two_delta_fine sets (mean popcount / W = 391/16 and 209/8, about 25) run
// 30-40x slower sparse; the synthetic set (about 40/1024 = 0.04) runs 5-8x
// faster sparse. Those imply a per-flop cost between about 1 and 3; 8 errs
// towards all-pairs, whose worst case (W per window pair) is bounded, while
// a dense S * S^T is not. The cutover: sparse iff 8 * popcount < W.
constexpr double kSparseFlopCost = 8.0;

ClusterMethod ChooseClusterMethod(const SliceSet& slices, uint32_t threshold) {
  const uint32_t w = slices.words_per_slice(), n = slices.size();
  if (n < 2 || w == 0 || threshold == 0) return ClusterMethod::kAllPairs;
  const std::vector<uint32_t> pc = Popcounts(slices);
  const std::vector<uint32_t> order = ByPopcount(pc);
  double window_pairs = 0, overlap_bound = 0;
  for (size_t x = 0, y = 0; x < order.size(); ++x) {
    if (y < x + 1) y = x + 1;
    while (y < order.size() && pc[order[y]] - pc[order[x]] <= threshold) ++y;
    window_pairs += static_cast<double>(y - x - 1);
    overlap_bound += static_cast<double>(y - x - 1) * pc[order[x]];  // min(|A|, |B|) = |A|
  }
  const double sparse_cost = kSparseFlopCost * overlap_bound;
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
  out.method_used =
      method == ClusterMethod::kAuto
          ? (threshold == 0 ? ClusterMethod::kAllPairs : ChooseClusterMethod(slices, threshold))
          : method;
  if (threshold == 0 || n < 2) {
    out.cluster_of.resize(n);
    std::iota(out.cluster_of.begin(), out.cluster_of.end(), 0u);
    out.words = slices.words;
    return out;
  }
  const std::vector<uint32_t> pc = Popcounts(slices);
  const std::vector<uint32_t> by_pc = ByPopcount(pc);
  std::vector<uint32_t> pos(n);  // slice -> position in by_pc
  for (uint32_t q = 0; q < n; ++q) pos[by_pc[q]] = q;
  constexpr uint32_t kUnassigned = ~0u;
  std::vector<uint32_t> cluster(n, kUnassigned);

  // kSparse: every candidate pair up front (S * S^T), as CSR adjacency.
  // kAllPairs: each seed scans the still unassigned slices of its popcount
  // window (cost: clusters x window, far below all pairs when t is large).
  // Either way a seed's partner list is {unassigned m : |seed xor m| <= t}
  // sorted by (distance, index), so both give the same clustering.
  const bool sparse = out.method_used == ClusterMethod::kSparse;
  std::vector<uint32_t> adj_p;
  std::vector<std::pair<uint32_t, uint32_t>> adj;  // (distance, partner)
  if (sparse) {
    const PairList pairs = SparseCandidates(slices, threshold);
    adj_p.assign(n + 1, 0);
    for (const auto& [i, j] : pairs) {
      ++adj_p[i + 1];
      ++adj_p[j + 1];
    }
    for (uint32_t i = 0; i < n; ++i) adj_p[i + 1] += adj_p[i];
    adj.resize(adj_p[n]);
    std::vector<uint32_t> fill(adj_p.begin(), adj_p.end() - 1);
    for (const auto& [i, j] : pairs) {
      const uint32_t d = XorCount(&slices.words[size_t{i} * w], &slices.words[size_t{j} * w], w);
      adj[fill[i]++] = {d, j};
      adj[fill[j]++] = {d, i};
    }
  }
  std::vector<std::pair<uint32_t, uint32_t>> partners;
  auto collect = [&](uint32_t seed) {
    partners.clear();
    if (sparse) {
      for (uint32_t q = adj_p[seed]; q < adj_p[seed + 1]; ++q) {
        if (cluster[adj[q].second] == kUnassigned) partners.push_back(adj[q]);
      }
    } else {
      const uint64_t* sw = &slices.words[size_t{seed} * w];
      for (uint32_t q = pos[seed]; q-- > 0 && pc[by_pc[q]] + threshold >= pc[seed];) {
        const uint32_t m = by_pc[q];
        if (cluster[m] != kUnassigned) continue;
        const uint32_t d = XorCount(sw, &slices.words[size_t{m} * w], w);
        if (d <= threshold) partners.emplace_back(d, m);
      }
      for (uint32_t q = pos[seed] + 1; q < n && pc[by_pc[q]] <= pc[seed] + threshold; ++q) {
        const uint32_t m = by_pc[q];
        if (cluster[m] != kUnassigned) continue;
        const uint32_t d = XorCount(sw, &slices.words[size_t{m} * w], w);
        if (d <= threshold) partners.emplace_back(d, m);
      }
    }
    std::sort(partners.begin(), partners.end());
  };

  // Seeds by popcount descending, then index.
  std::vector<uint32_t> seeds(n);
  std::iota(seeds.begin(), seeds.end(), 0u);
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](uint32_t x, uint32_t y) { return pc[x] > pc[y]; });

  std::vector<std::vector<uint64_t>> reps;
  std::vector<uint64_t> trial(w);
  for (uint32_t seed : seeds) {
    if (cluster[seed] != kUnassigned) continue;
    const uint32_t id = static_cast<uint32_t>(reps.size());
    std::vector<uint64_t> rep(slices.words.begin() + size_t{seed} * w,
                              slices.words.begin() + size_t{seed + 1} * w);
    uint32_t min_member = pc[seed];
    cluster[seed] = id;
    collect(seed);
    for (const auto& [d, m] : partners) {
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
