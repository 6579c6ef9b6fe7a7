// 4D slice clustering (paper Section IV-E, done losslessly).
//
// The 4D layout stores one 2D slice (a rows x cols bit array) per 4D
// location code. At threshold t = 0 identical slices are stored once (the
// caller dedupes them before calling here). At t > 0 slices that differ by a
// few cells are merged into one cluster whose representative is the bitwise
// OR of its members: clustering can only ADD colliding cells (false
// positives), never remove one, so no false negative can arise from it.
//
// Candidate pairs come from the sparse slice-by-cell incidence matrix S
// (SuiteSparse CXSparse, S * S^T gives every |A and B| at once), or from an
// all-pairs popcount pass; both give the same candidates and, because the
// greedy pass only consumes candidates in a canonical order, the same output.
#ifndef CTAB_BUILDER_ENCODE_SLICE_CLUSTER_H_
#define CTAB_BUILDER_ENCODE_SLICE_CLUSTER_H_

#include <cstdint>
#include <utility>
#include <vector>

namespace ctab {

struct SliceSet {               // distinct slices, t = 0 dedupe already done
  uint32_t rows = 0, cols = 0;  // bits r*cols + c, W = ceil(rows*cols/64) words per slice
  std::vector<uint64_t> words;  // slice s at [s*W, (s+1)*W)
  std::vector<uint64_t> uses;   // how many 4D nodes point at slice s (>= 1)

  uint32_t words_per_slice() const {
    return static_cast<uint32_t>((uint64_t{rows} * cols + 63) / 64);
  }
  uint32_t size() const {
    uint32_t w = words_per_slice();
    return w == 0 ? 0 : static_cast<uint32_t>(words.size() / w);
  }
};

enum class ClusterMethod { kAuto, kSparse, kAllPairs };

struct SliceClustering {
  std::vector<uint32_t> cluster_of;  // input slice s -> output slice id
  std::vector<uint64_t> words;       // output slices (each the bitwise OR of its members)
  uint64_t added_cells = 0;          // sum over nodes (weighted by uses) of |rep| - |member|
  ClusterMethod method_used = ClusterMethod::kAllPairs;
};

// Clusters so that every member differs from its representative by at most t cells
// (|rep xor member| = |rep| - |member| <= t since rep is the OR of members). t = 0: identity.
// Deterministic: same input, same output, whatever the method or thread count.
// Output slice ids are numbered in order of their smallest input slice index
// (so t = 0 gives cluster_of[s] == s and words == slices.words).
// REQUIRES: slices.words.size() == size() * W, slices.uses.size() == size().
// Thread-safe (no shared state).
SliceClustering ClusterSlices(const SliceSet& slices, uint32_t threshold,
                              ClusterMethod method = ClusterMethod::kAuto);

// Candidate pairs (i < j) with |slice i xor slice j| <= threshold, sorted by
// (i, j). Exposed for tests and benchmarks: both methods must return the
// same list. kAuto picks by size (see slice_cluster.cc for the cutover).
std::vector<std::pair<uint32_t, uint32_t>> CandidatePairs(const SliceSet& slices,
                                                          uint32_t threshold, ClusterMethod method);

// The method kAuto picks for this input.
ClusterMethod ChooseClusterMethod(const SliceSet& slices, uint32_t threshold);

}  // namespace ctab

#endif  // CTAB_BUILDER_ENCODE_SLICE_CLUSTER_H_
