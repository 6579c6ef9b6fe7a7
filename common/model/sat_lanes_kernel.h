// The kernel of ObbOverlapLanes (sat_lanes.h), generic in its lane type V
// so that sat_lanes.cc runs it on SSE2 lanes (Sse2 below), sat_lanes_avx.cc
// on AVX lanes, and sat_lanes_test also on deliberately altered lanes (the
// test must see those differ).
//
// V provides: type T (kWidth doubles), Load15 (x[k] lane j = p[j][k] for
// k < 15), Splat, Add, Sub, Mul, Abs and GtMask (bit j: lane j's a > b;
// false on NaN).
//
// Every step below is the operation, on the operands, that
// ObbOverlapWithEpsilon (sat.cc) performs for one pair; the comments name
// the scalar expression each step reproduces.
#ifndef CTAB_COMMON_MODEL_SAT_LANES_KERNEL_H_
#define CTAB_COMMON_MODEL_SAT_LANES_KERNEL_H_

#include <emmintrin.h>

#include <cstdint>

#include "common/model/lane_ops_sse2.h"
#include "common/model/sat_lanes.h"

// Internal linkage: sat_lanes_avx.cc compiles this header for AVX, so no
// function of it may be shared with the baseline translation units.
namespace ctab::sat_lanes {
namespace {

// Two lanes of SSE2, the x86-64 baseline: each operation is the scalar one
// (addsd, mulsd ...) on each lane.
struct Sse2 : lane_ops::Sse2Ops {
  static void Load15(const double* const* p, T* x) {
    for (int k = 0; k < 14; k += 2) {
      const T u = _mm_loadu_pd(p[0] + k), v = _mm_loadu_pd(p[1] + k);
      x[k] = _mm_unpacklo_pd(u, v);
      x[k + 1] = _mm_unpackhi_pd(u, v);
    }
    x[14] = _mm_set_pd(p[1][14], p[0][14]);
  }
};

// The values every axis test reads, for W pairs.
template <class V>
struct Terms {
  using T = typename V::T;
  T R[3][3];     // R(i, j) = a_i . b_j
  T AbsR[3][3];  // |R(i, j)| + r_epsilon
  T Tv[3];       // A^T (c_b - c_a)
  T ea[3], eb[3];
  T slack;  // t_epsilon * |T|_1
  T reach_a[3], reach_b[3];  // AabbReach (pretest.h)
  T gap[3];                  // (|c_a - c_b| - reach_a) - reach_b
};

// AabbReach(box): sum_j |axes(k, j)| half_j, rows 0 and 1 summed as
// (x0 + x1) + x2 and row 2 as x0 + (x1 + x2), Eigen's order (pretest.h).
template <class V>
void Reach(const typename V::T* axes, const typename V::T* half, typename V::T* reach) noexcept {
  using T = typename V::T;
  for (int k = 0; k < 3; ++k) {
    const T x0 = V::Mul(V::Abs(axes[k]), half[0]);
    const T x1 = V::Mul(V::Abs(axes[3 + k]), half[1]);
    const T x2 = V::Mul(V::Abs(axes[6 + k]), half[2]);
    reach[k] = k < 2 ? V::Add(V::Add(x0, x1), x2) : V::Add(x0, V::Add(x1, x2));
  }
}

// The terms of the pairs lane[0..W) (each a job).
template <class V>
void ComputeTerms(const SatLaneJob* const* lane, double r_epsilon, double t_epsilon,
                  Terms<V>* out) noexcept {
  using T = typename V::T;
  constexpr int W = V::kWidth;
  const double* p[W];
  T a_box[15], b_box[15];  // centre 0..2, axes 3..11 (A(r, c) at 3 + 3 c + r), half 12..14
  for (int j = 0; j < W; ++j) p[j] = lane[j]->a;
  V::Load15(p, a_box);
  for (int j = 0; j < W; ++j) p[j] = lane[j]->b;
  V::Load15(p, b_box);
  const T* A = a_box + 3;
  const T* B = b_box + 3;
  T d[3];  // b.center - a.center
  for (int k = 0; k < 3; ++k) {
    d[k] = V::Sub(b_box[k], a_box[k]);
    out->ea[k] = a_box[12 + k];
    out->eb[k] = b_box[12 + k];
  }
  // The pre-test's gap (AabbsApart): |c_a - c_b| is |d| (x - y = -(y - x)
  // in IEEE arithmetic), then minus each reach in turn.
  Reach<V>(A, out->ea, out->reach_a);
  Reach<V>(B, out->eb, out->reach_b);
  for (int k = 0; k < 3; ++k) {
    out->gap[k] = V::Sub(V::Sub(V::Abs(d[k]), out->reach_a[k]), out->reach_b[k]);
  }
  const T r_eps = V::Splat(r_epsilon);
  for (int i = 0; i < 3; ++i) {
    // Column i of A is row i of A^T: (A(0,i) x0 + A(1,i) x1) + A(2,i) x2.
    const T* a = A + 3 * i;
    for (int j = 0; j < 3; ++j) {
      const T* b = B + 3 * j;
      out->R[i][j] = V::Add(V::Add(V::Mul(a[0], b[0]), V::Mul(a[1], b[1])), V::Mul(a[2], b[2]));
      out->AbsR[i][j] = V::Add(V::Abs(out->R[i][j]), r_eps);  // R.cwiseAbs().array() + r_epsilon
    }
    out->Tv[i] = V::Add(V::Add(V::Mul(a[0], d[0]), V::Mul(a[1], d[1])), V::Mul(a[2], d[2]));
  }
  // t_epsilon * T.cwiseAbs().sum()
  out->slack = V::Mul(V::Splat(t_epsilon),
                      V::Add(V::Add(V::Abs(out->Tv[0]), V::Abs(out->Tv[1])), V::Abs(out->Tv[2])));
}

// Bit j: job j's pair passes the pre-test at aabb_apart (no gap component
// > aabb_apart; +infinity: no pre-test) and overlaps
// (ObbOverlapWithEpsilon).
template <class V>
uint32_t Run(const SatLaneJob* jobs, int n, double r_epsilon, double t_epsilon,
             double aabb_apart) noexcept {
  using T = typename V::T;
  constexpr int W = V::kWidth;
  constexpr unsigned kAll = (1u << W) - 1;
  uint32_t out = 0;
  for (int g = 0; g < n; g += W) {
    const SatLaneJob* lane[W];
    for (int j = 0; j < W; ++j) lane[j] = &jobs[g + j < n ? g + j : n - 1];
    Terms<V> t;
    ComputeTerms<V>(lane, r_epsilon, t_epsilon, &t);
    const T* ea = t.ea;
    const T* eb = t.eb;
    // Bit j: lane j is apart by the pre-test, or has a separating axis
    // (some |s| > r + slack).
    const T limit = V::Splat(aabb_apart);
    unsigned apart =
        V::GtMask(t.gap[0], limit) | V::GtMask(t.gap[1], limit) | V::GtMask(t.gap[2], limit);
    // Face normals of a: eb[0] * AbsR(i, 0) + eb[1] * AbsR(i, 1) + eb[2] * AbsR(i, 2).
    for (int i = 0; i < 3 && apart != kAll; ++i) {
      const T rb = V::Add(V::Add(V::Mul(eb[0], t.AbsR[i][0]), V::Mul(eb[1], t.AbsR[i][1])),
                          V::Mul(eb[2], t.AbsR[i][2]));
      apart |= V::GtMask(V::Abs(t.Tv[i]), V::Add(V::Add(ea[i], rb), t.slack));
    }
    // Face normals of b.
    if (apart != kAll) {
      for (int j = 0; j < 3; ++j) {
        const T s = V::Add(V::Add(V::Mul(t.Tv[0], t.R[0][j]), V::Mul(t.Tv[1], t.R[1][j])),
                           V::Mul(t.Tv[2], t.R[2][j]));
        const T ra = V::Add(V::Add(V::Mul(ea[0], t.AbsR[0][j]), V::Mul(ea[1], t.AbsR[1][j])),
                            V::Mul(ea[2], t.AbsR[2][j]));
        apart |= V::GtMask(V::Abs(s), V::Add(V::Add(ra, eb[j]), t.slack));
      }
    }
    // Edge cross products a_i x b_j.
    for (int i = 0; i < 3 && apart != kAll; ++i) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
      for (int j = 0; j < 3; ++j) {
        const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
        // T[i2] * R(i1, j) - T[i1] * R(i2, j)
        const T s = V::Sub(V::Mul(t.Tv[i2], t.R[i1][j]), V::Mul(t.Tv[i1], t.R[i2][j]));
        // ea[i1] * AbsR(i2, j) + ea[i2] * AbsR(i1, j)
        const T ra = V::Add(V::Mul(ea[i1], t.AbsR[i2][j]), V::Mul(ea[i2], t.AbsR[i1][j]));
        // eb[j1] * AbsR(i, j2) + eb[j2] * AbsR(i, j1)
        const T rb = V::Add(V::Mul(eb[j1], t.AbsR[i][j2]), V::Mul(eb[j2], t.AbsR[i][j1]));
        apart |= V::GtMask(V::Abs(s), V::Add(V::Add(ra, rb), t.slack));
      }
    }
    const unsigned real = n - g >= W ? kAll : (1u << (n - g)) - 1;  // padding lanes repeat
    out |= uint32_t{~apart & real} << g;
  }
  return out;
}

}  // namespace
}  // namespace ctab::sat_lanes

#endif  // CTAB_COMMON_MODEL_SAT_LANES_KERNEL_H_
