// The sampler's hot-loop SAT: exactly ObbOverlap (common/model/sat.cc),
// only cheaper when the boxes are separated.
//
// Why it returns the same boolean for every input: ObbOverlap is the AND of
// 15 independent axis tests; this function evaluates each test with the
// same floating-point operations in the same order (the products R(i, j),
// T[i] and the slack written out left to right, which is the order Eigen
// evaluates A^T * B, A^T * v and cwiseAbs().sum() for 3x3 fixed sizes: a
// 3e6-sample bitwise comparison found no difference, while the other
// association differs in ~30 % of samples), and only changes the ORDER of
// the tests, which an AND does not see. It computes R's entries only when a
// test needs them, and tries first the axes that separate most often in the
// builds (measured on two_delta_fine, 2.1e8 calls: a0 x b0 separates 31 %,
// the face normals a2, a1, b1 another 25 %; 44 % overlap).
// fast_sat_test compares it with ObbOverlap on random and near-touching
// boxes. Arithmetic must stay free of FMA contraction: the build uses no
// -march flags (x86-64 SSE2), as does sat.cc.
// Thread safety: pure function.
#ifndef CTAB_BUILDER_SAMPLE_FAST_SAT_H_
#define CTAB_BUILDER_SAMPLE_FAST_SAT_H_

#include <cmath>

#include "common/model/obb.h"
#include "common/model/sat.h"

namespace ctab {

inline bool FastObbOverlap(const Obb& a, const Obb& b) noexcept {
  constexpr double eps = kSatEpsilon;
  const double* A = a.axes.data();  // column-major: A[3 * i + k] = (a_i)_k
  const double* B = b.axes.data();
  const double ea[3] = {a.half[0], a.half[1], a.half[2]};
  const double eb[3] = {b.half[0], b.half[1], b.half[2]};
  const double d[3] = {b.center[0] - a.center[0], b.center[1] - a.center[1],
                       b.center[2] - a.center[2]};
  double T[3];
  for (int i = 0; i < 3; ++i) T[i] = A[3 * i] * d[0] + A[3 * i + 1] * d[1] + A[3 * i + 2] * d[2];
  const double slack = eps * (std::abs(T[0]) + std::abs(T[1]) + std::abs(T[2]));
  double R[3][3], AbsR[3][3];
  auto set = [&](int i, int j) {
    R[i][j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
    AbsR[i][j] = std::abs(R[i][j]) + eps;
  };
  auto face_a = [&](int i) {
    const double rb = eb[0] * AbsR[i][0] + eb[1] * AbsR[i][1] + eb[2] * AbsR[i][2];
    return std::abs(T[i]) > ea[i] + rb + slack;
  };
  auto face_b = [&](int j) {
    const double s = T[0] * R[0][j] + T[1] * R[1][j] + T[2] * R[2][j];
    const double ra = ea[0] * AbsR[0][j] + ea[1] * AbsR[1][j] + ea[2] * AbsR[2][j];
    return std::abs(s) > ra + eb[j] + slack;
  };
  auto edge = [&](int i, int j) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    const double s = T[i2] * R[i1][j] - T[i1] * R[i2][j];
    const double ra = ea[i1] * AbsR[i2][j] + ea[i2] * AbsR[i1][j];
    const double rb = eb[j1] * AbsR[i][j2] + eb[j2] * AbsR[i][j1];
    return std::abs(s) > ra + rb + slack;
  };
  // a0 x b0 needs R(1,0), R(2,0), R(0,1), R(0,2).
  set(1, 0);
  set(2, 0);
  set(0, 1);
  set(0, 2);
  if (edge(0, 0)) return false;
  set(2, 1);
  set(2, 2);
  if (face_a(2)) return false;
  set(1, 1);
  set(1, 2);
  if (face_a(1)) return false;
  if (face_b(1)) return false;
  set(0, 0);
  if (face_a(0)) return false;
  if (face_b(0) || face_b(2)) return false;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if ((i != 0 || j != 0) && edge(i, j)) return false;
    }
  }
  return true;
}

// Body-pair sets as bit masks: bit i * nb + j stands for body i of one side
// and body j of the other. They hold every pair only while na * nb <= 64
// (kMaskPairs); callers with more bodies pass kAllPairs and get no pruning.
inline constexpr int kMaskPairs = 64;
inline constexpr uint64_t kAllPairs = ~uint64_t{0};
inline bool PairAllowed(uint64_t allowed, int pair) {
  return pair >= kMaskPairs || ((allowed >> pair) & 1u) != 0;
}

// True if some body i of one side overlaps some body j of the other: per
// pair the AABB test, then FastObbOverlap. Shared by the cell test
// (robot_cells, sampler) and the block test (culling_pyramid).
//   hint: may be null; the pair index i * nb + j to try first, and on a hit
//     the pair that overlapped (the next call usually hits it again). A hint
//     found apart is not tried twice.
//   filter_b: may be null; a box containing all of b's bodies. A body of a
//     that misses it misses every body of b, so skipping it changes nothing
//     but the cost.
//   allowed: only the pairs in this mask are tested; the caller passes the
//     pairs that its bounding volumes have not already proven apart, so the
//     answer is the same as with kAllPairs.
inline bool AnyBodyPairOverlaps(const Obb* oa, const Aabb* aa, int na, const Obb* ob,
                                const Aabb* ab, int nb, const Aabb* filter_b, int* hint,
                                uint64_t allowed = kAllPairs) noexcept {
  int tried = -1;
  if (hint != nullptr && *hint >= 0 && PairAllowed(allowed, *hint)) {
    const int i = *hint / nb, j = *hint % nb;
    if (aa[i].Overlaps(ab[j]) && FastObbOverlap(oa[i], ob[j])) return true;
    tried = *hint;
  }
  for (int i = 0; i < na; ++i) {
    if (filter_b != nullptr && !aa[i].Overlaps(*filter_b)) continue;
    for (int j = 0; j < nb; ++j) {
      const int pair = i * nb + j;
      if (pair == tried || !PairAllowed(allowed, pair)) continue;
      if (aa[i].Overlaps(ab[j]) && FastObbOverlap(oa[i], ob[j])) {
        if (hint != nullptr) *hint = pair;
        return true;
      }
    }
  }
  return false;
}

// The pairs of `allowed` whose boxes overlap (AABB test, then
// FastObbOverlap): the pairs AnyBodyPairOverlaps would find, all of them.
// REQUIRES: na * nb <= kMaskPairs.
inline uint64_t OverlappingPairs(const Obb* oa, const Aabb* aa, int na, const Obb* ob,
                                 const Aabb* ab, int nb, uint64_t allowed) noexcept {
  uint64_t out = 0;
  for (int i = 0; i < na; ++i) {
    for (int j = 0; j < nb; ++j) {
      const int pair = i * nb + j;
      if (((allowed >> pair) & 1u) != 0 && aa[i].Overlaps(ab[j]) && FastObbOverlap(oa[i], ob[j])) {
        out |= uint64_t{1} << pair;
      }
    }
  }
  return out;
}

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_FAST_SAT_H_
