// The lane arithmetic the SIMD kernels share (arm_lanes_kernel.h,
// sat_lanes_kernel.h) on two SSE2 lanes, the x86-64 baseline: each
// operation is the scalar one (addsd, mulsd, divsd, sqrtsd ...) on each
// lane, so a kernel written with them gives each lane the scalar result.
// A kernel's lane type derives from this and adds its loads and stores.
#ifndef CTAB_COMMON_MODEL_LANE_OPS_SSE2_H_
#define CTAB_COMMON_MODEL_LANE_OPS_SSE2_H_

#include <emmintrin.h>

// Internal linkage: the AVX translation units include this header too (the
// kernels name both lane types), so no function of it may be shared with
// the baseline ones.
namespace ctab::lane_ops {
namespace {

struct Sse2Ops {
  using T = __m128d;
  static constexpr int kWidth = 2;
  static T Splat(double x) { return _mm_set1_pd(x); }
  static T Add(T a, T b) { return _mm_add_pd(a, b); }
  static T Sub(T a, T b) { return _mm_sub_pd(a, b); }
  static T Mul(T a, T b) { return _mm_mul_pd(a, b); }
  static T Div(T a, T b) { return _mm_div_pd(a, b); }
  static T Sqrt(T a) { return _mm_sqrt_pd(a); }
  static T Abs(T a) { return _mm_andnot_pd(_mm_set1_pd(-0.0), a); }  // fabs: clears the sign
  // maxpd(x, y) is x > y ? x : y, which is std::max(y, x) = (y < x) ? x : y
  // (NaN and equal operands give y in both).
  static T Max(T x, T y) { return _mm_max_pd(x, y); }
  // Ordered: false on NaN, as the scalar <= and >.
  static unsigned LeMask(T a, T b) {
    return static_cast<unsigned>(_mm_movemask_pd(_mm_cmple_pd(a, b)));
  }
  static unsigned GtMask(T a, T b) {
    return static_cast<unsigned>(_mm_movemask_pd(_mm_cmpgt_pd(a, b)));
  }
};

}  // namespace
}  // namespace ctab::lane_ops

#endif  // CTAB_COMMON_MODEL_LANE_OPS_SSE2_H_
