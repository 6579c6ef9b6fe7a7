// The SAT lanes (sat_lanes.h) on four AVX lanes (vaddpd, vmulpd, vcmppd ... on ymm
// registers: the scalar operations on each lane), for CPUs that have AVX;
// sat_lanes.cc chooses at run time. AVX only, never FMA: the target below
// names no "fma", and the model is compiled with -ffp-contract=off.
#include <immintrin.h>

#include <cstdint>

#include "common/model/sat_lanes.h"

// Everything below is compiled for AVX; the kernel has internal linkage
// (sat_lanes_kernel.h), so nothing here reaches baseline code.
#pragma GCC push_options
#pragma GCC target("avx")

#include "common/model/lane_ops_avx.h"
#include "common/model/sat_lanes_kernel.h"

namespace ctab {
namespace {

struct Avx : lane_ops::AvxOps {
  // Four lanes' 15 doubles as four 4 x 4 transposes (the last one reads
  // doubles 11..14, so that no load passes the box's end).
  static void Load15(const double* const* p, T* x) {
    static constexpr int kAt[4] = {0, 4, 8, 11};
    for (const int k : kAt) {
      const T r0 = _mm256_loadu_pd(p[0] + k), r1 = _mm256_loadu_pd(p[1] + k);
      const T r2 = _mm256_loadu_pd(p[2] + k), r3 = _mm256_loadu_pd(p[3] + k);
      const T lo01 = _mm256_unpacklo_pd(r0, r1), hi01 = _mm256_unpackhi_pd(r0, r1);
      const T lo23 = _mm256_unpacklo_pd(r2, r3), hi23 = _mm256_unpackhi_pd(r2, r3);
      x[k] = _mm256_permute2f128_pd(lo01, lo23, 0x20);
      x[k + 1] = _mm256_permute2f128_pd(hi01, hi23, 0x20);
      x[k + 2] = _mm256_permute2f128_pd(lo01, lo23, 0x31);
      x[k + 3] = _mm256_permute2f128_pd(hi01, hi23, 0x31);
    }
  }
};

}  // namespace

uint32_t ObbLanesAvx(const SatLaneJob* jobs, int n, double r_epsilon, double t_epsilon,
                     double aabb_apart) noexcept {
  return sat_lanes::Run<Avx>(jobs, n, r_epsilon, t_epsilon, aabb_apart);
}

}  // namespace ctab

#pragma GCC pop_options
