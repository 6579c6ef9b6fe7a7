// The lane arithmetic the SIMD kernels share (lane_ops_sse2.h) on four AVX
// lanes (vaddpd, vmulpd, vdivpd, vsqrtpd ... on ymm registers: the scalar
// operations on each lane). Include only where AVX is the target (after
// `#pragma GCC target("avx")`, as arm_lanes_avx.cc and sat_lanes_avx.cc
// do); AVX only, never FMA.
#ifndef CTAB_COMMON_MODEL_LANE_OPS_AVX_H_
#define CTAB_COMMON_MODEL_LANE_OPS_AVX_H_

#include <immintrin.h>

namespace ctab::lane_ops {
namespace {

struct AvxOps {
  using T = __m256d;
  static constexpr int kWidth = 4;
  static T Splat(double x) { return _mm256_set1_pd(x); }
  static T Add(T a, T b) { return _mm256_add_pd(a, b); }
  static T Sub(T a, T b) { return _mm256_sub_pd(a, b); }
  static T Mul(T a, T b) { return _mm256_mul_pd(a, b); }
  static T Div(T a, T b) { return _mm256_div_pd(a, b); }
  static T Sqrt(T a) { return _mm256_sqrt_pd(a); }
  static T Abs(T a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }  // fabs
  // vmaxpd(x, y) is x > y ? x : y, as maxpd (lane_ops_sse2.h).
  static T Max(T x, T y) { return _mm256_max_pd(x, y); }
  // Ordered, non-signalling: false on NaN, as the scalar <= and >.
  static unsigned LeMask(T a, T b) {
    return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_LE_OQ)));
  }
  static unsigned GtMask(T a, T b) {
    return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_GT_OQ)));
  }
};

}  // namespace
}  // namespace ctab::lane_ops

#endif  // CTAB_COMMON_MODEL_LANE_OPS_AVX_H_
