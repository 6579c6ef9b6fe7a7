// ArmBoxLanes on four AVX lanes (vaddpd, vmulpd, vdivpd, vsqrtpd ... on
// ymm registers: the scalar operations on each lane), for CPUs that have
// AVX; arm_lanes.cc chooses at run time. AVX only, never FMA: the target
// below names no "fma", and the model is compiled with -ffp-contract=off.
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "common/model/arm_lanes.h"

// Everything below is compiled for AVX; the kernel has internal linkage
// (arm_lanes_kernel.h), so nothing here reaches baseline code.
#pragma GCC push_options
#pragma GCC target("avx")

#include "common/model/arm_lanes_kernel.h"

namespace ctab {
namespace {

struct Avx {
  using T = __m256d;
  static constexpr int kWidth = 4;
  static T Gather(const double* const* p) { return _mm256_set_pd(*p[3], *p[2], *p[1], *p[0]); }
  static void Scatter(T x, double* const* p) {
    const __m128d lo = _mm256_castpd256_pd128(x), hi = _mm256_extractf128_pd(x, 1);
    _mm_storel_pd(p[0], lo);
    _mm_storeh_pd(p[1], lo);
    _mm_storel_pd(p[2], hi);
    _mm_storeh_pd(p[3], hi);
  }
  static T Splat(double x) { return _mm256_set1_pd(x); }
  static T Add(T a, T b) { return _mm256_add_pd(a, b); }
  static T Sub(T a, T b) { return _mm256_sub_pd(a, b); }
  static T Mul(T a, T b) { return _mm256_mul_pd(a, b); }
  static T Div(T a, T b) { return _mm256_div_pd(a, b); }
  static T Sqrt(T a) { return _mm256_sqrt_pd(a); }
  static T Abs(T a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }  // fabs
  // vmaxpd(x, y) is x > y ? x : y, as maxpd (arm_lanes_kernel.h, Sse2).
  static T Max(T x, T y) { return _mm256_max_pd(x, y); }
  // Ordered, non-signalling: false on NaN, as the scalar <= and >.
  static unsigned LeMask(T a, T b) {
    return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_LE_OQ)));
  }
  static unsigned GtMask(T a, T b) {
    return static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_GT_OQ)));
  }
  static T Dot3(const T* a, const T* b) {
    return Add(Add(Mul(a[0], b[0]), Mul(a[1], b[1])), Mul(a[2], b[2]));
  }
};

}  // namespace

uint64_t ArmBoxLanesAvx(const ArmLaneJob* jobs, int n) noexcept {
  return arm_lanes::Run<Avx>(jobs, n);
}

}  // namespace ctab

#pragma GCC pop_options
