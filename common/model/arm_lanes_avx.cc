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
#include "common/model/lane_ops_avx.h"

namespace ctab {
namespace {

struct Avx : lane_ops::AvxOps {
  static T Gather(const double* const* p) { return _mm256_set_pd(*p[3], *p[2], *p[1], *p[0]); }
  static void Scatter(T x, double* const* p) {
    const __m128d lo = _mm256_castpd256_pd128(x), hi = _mm256_extractf128_pd(x, 1);
    _mm_storel_pd(p[0], lo);
    _mm_storeh_pd(p[1], lo);
    _mm_storel_pd(p[2], hi);
    _mm_storeh_pd(p[3], hi);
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
