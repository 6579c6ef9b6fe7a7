// The sampler's leaf test eight boxes at a time: one box `a` against up to
// kLanes boxes b_l (stored as a structure of arrays), per lane exactly
//   a_box.Overlaps(b_l's AABB) && FastObbOverlap(a, b_l)
// (fast_sat.h, itself exactly ObbOverlap), as a bit mask.
//
// Why every kernel returns the same bits: each lane evaluates each of the 15
// axis tests with the same IEEE double operations on the same operands in
// the same order as FastObbOverlap (products, then sums left to right, the
// same comparisons, NaN compares false as in C++), and IEEE +, -, *, |x| are
// exact functions of their operands whichever register width computes
// them. Only the ORDER of the tests and when to stop change, which the AND
// over the tests does not see. What would break it is contraction of a
// product and a sum into a fused multiply-add (one rounding instead of two):
// GCC contracts even intrinsics when the target has FMA (AVX-512F does) and
// -ffp-contract=fast is its C++ default, so the kernels below are compiled
// with fp-contract off, and fast_sat_test compares every kernel the CPU has
// with the scalar one and with ObbOverlap bit for bit, at random and within
// ulps of contact, where a single fused rounding shows.
//
// Kernels: kScalar (portable, the reference) and, on x86-64 with GCC or
// Clang, kAvx512 (one 512-bit register per quantity) and kAvx2 (two halves
// of four lanes), chosen at run time by what the CPU has (the build itself
// uses no -march flag).
// Thread safety: pure functions.
#ifndef CTAB_BUILDER_SAMPLE_FAST_SAT_LANES_H_
#define CTAB_BUILDER_SAMPLE_FAST_SAT_LANES_H_

#include <cstdint>

#include "builder/sample/fast_sat.h"
#include "common/model/obb.h"
#include "common/model/sat.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define CTAB_LANES_AVX512 1
#endif

namespace ctab {

inline constexpr int kLanes = 8;

// Up to kLanes AABBs: component k of lane l at lo[k][l], hi[k][l].
struct alignas(64) AabbLanes {
  double lo[3][kLanes] = {};
  double hi[3][kLanes] = {};

  void Set(int lane, const Aabb& box) {
    for (int k = 0; k < 3; ++k) {
      lo[k][lane] = box.lo[k];
      hi[k][lane] = box.hi[k];
    }
  }
  Aabb Get(int lane) const {
    Aabb box;
    for (int k = 0; k < 3; ++k) {
      box.lo[k] = lo[k][lane];
      box.hi[k] = hi[k][lane];
    }
    return box;
  }
};

// Up to kLanes OBBs with their AABBs. axes[3 * i + k][l] = component k of
// axis i of lane l (Obb::axes.data() order, column-major).
struct alignas(64) ObbLanes {
  double center[3][kLanes] = {};
  double axes[9][kLanes] = {};
  double half[3][kLanes] = {};
  AabbLanes bounds;

  void Set(int lane, const Obb& box, const Aabb& aabb) {
    const double* ax = box.axes.data();
    for (int k = 0; k < 3; ++k) {
      center[k][lane] = box.center[k];
      half[k][lane] = box.half[k];
    }
    for (int q = 0; q < 9; ++q) axes[q][lane] = ax[q];
    bounds.Set(lane, aabb);
  }
  Obb Get(int lane) const {
    Obb box;
    double* ax = box.axes.data();
    for (int k = 0; k < 3; ++k) {
      box.center[k] = center[k][lane];
      box.half[k] = half[k][lane];
    }
    for (int q = 0; q < 9; ++q) ax[q] = axes[q][lane];
    return box;
  }
};

enum class LanesKernel { kScalar, kAvx512, kAvx2 };

// Bit l set iff bit l of `active` is set and a_box.Overlaps(b.Get(l)).
using AabbLanesFn = uint32_t (*)(const Aabb& a_box, const AabbLanes& b, uint32_t active);
// Bit l set iff bit l of `active` is set, a_box.Overlaps(b.bounds.Get(l))
// and FastObbOverlap(a, b.Get(l)).
using ObbLanesFn = uint32_t (*)(const Obb& a, const Aabb& a_box, const ObbLanes& b,
                                uint32_t active);

// ---- kScalar: the definition ------------------------------------------------

inline uint32_t AabbLanesScalar(const Aabb& a_box, const AabbLanes& b, uint32_t active) {
  uint32_t out = 0;
  for (int l = 0; l < kLanes; ++l) {
    if (((active >> l) & 1u) != 0 && a_box.Overlaps(b.Get(l))) out |= 1u << l;
  }
  return out;
}

inline uint32_t ObbLanesScalar(const Obb& a, const Aabb& a_box, const ObbLanes& b,
                               uint32_t active) {
  uint32_t out = 0;
  for (int l = 0; l < kLanes; ++l) {
    if (((active >> l) & 1u) != 0 && a_box.Overlaps(b.bounds.Get(l)) &&
        FastObbOverlap(a, b.Get(l))) {
      out |= 1u << l;
    }
  }
  return out;
}

// ---- kAvx512 ----------------------------------------------------------------

#ifdef CTAB_LANES_AVX512
// The whole region (lambdas included: a target attribute on the functions
// would not reach them) for AVX-512F, and, see the file comment, no fused
// multiply-add.
#ifdef __clang__
#pragma clang attribute push(__attribute__((target("avx512f"))), apply_to = function)
#pragma clang fp contract(off)
#else
#pragma GCC push_options
#pragma GCC target("avx512f")
#pragma GCC optimize("fp-contract=off")
#endif

inline uint32_t AabbLanesAvx512(const Aabb& a_box, const AabbLanes& b, uint32_t active) {
  __mmask8 m = static_cast<__mmask8>(active);
  for (int k = 0; k < 3; ++k) {
    // a.lo <= b.hi and b.lo <= a.hi, ordered (false on NaN) as C++ <=.
    m = _mm512_mask_cmp_pd_mask(m, _mm512_set1_pd(a_box.lo[k]), _mm512_load_pd(b.hi[k]),
                                _CMP_LE_OQ);
    m = _mm512_mask_cmp_pd_mask(m, _mm512_load_pd(b.lo[k]), _mm512_set1_pd(a_box.hi[k]),
                                _CMP_LE_OQ);
  }
  return m;
}

inline uint32_t ObbLanesAvx512(const Obb& a, const Aabb& a_box, const ObbLanes& b,
                               uint32_t active) {
  __mmask8 live = static_cast<__mmask8>(AabbLanesAvx512(a_box, b.bounds, active));
  if (live == 0) return 0;
  const __m512d eps = _mm512_set1_pd(kSatEpsilon);
  const double* A = a.axes.data();  // broadcast: a's axis i component k at A[3 * i + k]
  __m512d ea[3], eb[3], T[3];
  for (int k = 0; k < 3; ++k) {
    ea[k] = _mm512_set1_pd(a.half[k]);
    eb[k] = _mm512_load_pd(b.half[k]);
  }
  {
    __m512d d[3];
    for (int k = 0; k < 3; ++k) {
      d[k] = _mm512_sub_pd(_mm512_load_pd(b.center[k]), _mm512_set1_pd(a.center[k]));
    }
    for (int i = 0; i < 3; ++i) {
      T[i] = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(A[3 * i]), d[0]),
                                         _mm512_mul_pd(_mm512_set1_pd(A[3 * i + 1]), d[1])),
                           _mm512_mul_pd(_mm512_set1_pd(A[3 * i + 2]), d[2]));
    }
  }
  const __m512d slack = _mm512_mul_pd(
      eps,
      _mm512_add_pd(_mm512_add_pd(_mm512_abs_pd(T[0]), _mm512_abs_pd(T[1])), _mm512_abs_pd(T[2])));
  __m512d R[3][3], AbsR[3][3];
  auto set = [&](int i, int j) {
    // A[3i] * B[3j] + A[3i+1] * B[3j+1] + A[3i+2] * B[3j+2], left to right.
    R[i][j] = _mm512_add_pd(
        _mm512_add_pd(
            _mm512_mul_pd(_mm512_set1_pd(A[3 * i]), _mm512_load_pd(b.axes[3 * j])),
            _mm512_mul_pd(_mm512_set1_pd(A[3 * i + 1]), _mm512_load_pd(b.axes[3 * j + 1]))),
        _mm512_mul_pd(_mm512_set1_pd(A[3 * i + 2]), _mm512_load_pd(b.axes[3 * j + 2])));
    AbsR[i][j] = _mm512_add_pd(_mm512_abs_pd(R[i][j]), eps);
  };
  // Each returns the lanes of `live` the axis separates.
  auto face_a = [&](int i) {
    const __m512d rb = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(eb[0], AbsR[i][0]), _mm512_mul_pd(eb[1], AbsR[i][1])),
        _mm512_mul_pd(eb[2], AbsR[i][2]));
    return _mm512_mask_cmp_pd_mask(live, _mm512_abs_pd(T[i]),
                                   _mm512_add_pd(_mm512_add_pd(ea[i], rb), slack), _CMP_GT_OQ);
  };
  auto face_b = [&](int j) {
    const __m512d s =
        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(T[0], R[0][j]), _mm512_mul_pd(T[1], R[1][j])),
                      _mm512_mul_pd(T[2], R[2][j]));
    const __m512d ra = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(ea[0], AbsR[0][j]), _mm512_mul_pd(ea[1], AbsR[1][j])),
        _mm512_mul_pd(ea[2], AbsR[2][j]));
    return _mm512_mask_cmp_pd_mask(live, _mm512_abs_pd(s),
                                   _mm512_add_pd(_mm512_add_pd(ra, eb[j]), slack), _CMP_GT_OQ);
  };
  auto edge = [&](int i, int j) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    const __m512d s = _mm512_sub_pd(_mm512_mul_pd(T[i2], R[i1][j]), _mm512_mul_pd(T[i1], R[i2][j]));
    const __m512d ra =
        _mm512_add_pd(_mm512_mul_pd(ea[i1], AbsR[i2][j]), _mm512_mul_pd(ea[i2], AbsR[i1][j]));
    const __m512d rb =
        _mm512_add_pd(_mm512_mul_pd(eb[j1], AbsR[i][j2]), _mm512_mul_pd(eb[j2], AbsR[i][j1]));
    return _mm512_mask_cmp_pd_mask(live, _mm512_abs_pd(s),
                                   _mm512_add_pd(_mm512_add_pd(ra, rb), slack), _CMP_GT_OQ);
  };
  // FastObbOverlap's order (most often separating first), stopping when no
  // live lane is left.
  set(1, 0);
  set(2, 0);
  set(0, 1);
  set(0, 2);
  live &= static_cast<__mmask8>(~edge(0, 0));
  if (live == 0) return 0;
  set(2, 1);
  set(2, 2);
  live &= static_cast<__mmask8>(~face_a(2));
  set(1, 1);
  set(1, 2);
  live &= static_cast<__mmask8>(~face_a(1));
  live &= static_cast<__mmask8>(~face_b(1));
  if (live == 0) return 0;
  set(0, 0);
  live &= static_cast<__mmask8>(~face_a(0));
  live &= static_cast<__mmask8>(~face_b(0));
  live &= static_cast<__mmask8>(~face_b(2));
  if (live == 0) return 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != 0 || j != 0) live &= static_cast<__mmask8>(~edge(i, j));
    }
  }
  return live;
}

#ifdef __clang__
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif  // CTAB_LANES_AVX512

// ---- kAvx2 ------------------------------------------------------------------

#ifdef CTAB_LANES_AVX512
// AVX2 without FMA (avx2 does not imply fma): nothing to contract, and
// fp-contract off all the same.
#ifdef __clang__
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#pragma clang fp contract(off)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#pragma GCC optimize("fp-contract=off")
#endif

inline uint32_t AabbLanesAvx2(const Aabb& a_box, const AabbLanes& b, uint32_t active) {
  uint32_t out = 0;
  for (int half = 0; half < 2; ++half) {
    const int o = 4 * half;
    __m256d m = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    for (int k = 0; k < 3; ++k) {
      m = _mm256_and_pd(
          m, _mm256_cmp_pd(_mm256_set1_pd(a_box.lo[k]), _mm256_loadu_pd(b.hi[k] + o), _CMP_LE_OQ));
      m = _mm256_and_pd(
          m, _mm256_cmp_pd(_mm256_loadu_pd(b.lo[k] + o), _mm256_set1_pd(a_box.hi[k]), _CMP_LE_OQ));
    }
    out |= static_cast<uint32_t>(_mm256_movemask_pd(m)) << o;
  }
  return out & active;
}

// The AVX-512 kernel's arithmetic on four lanes at a time (lanes 0-3, then
// 4-7); a comparison's lanes come out as movemask bits.
inline uint32_t ObbLanesAvx2(const Obb& a, const Aabb& a_box, const ObbLanes& b, uint32_t active) {
  const uint32_t all = AabbLanesAvx2(a_box, b.bounds, active);
  uint32_t out = 0;
  const double* A = a.axes.data();
  for (int half = 0; half < 2; ++half) {
    const int o = 4 * half;
    uint32_t live = (all >> o) & 0xfu;
    if (live == 0) continue;
    const __m256d eps = _mm256_set1_pd(kSatEpsilon);
    const __m256d sign = _mm256_set1_pd(-0.0);
    auto abs = [&](__m256d x) { return _mm256_andnot_pd(sign, x); };
    auto gt = [&](__m256d x, __m256d y) {
      return static_cast<uint32_t>(_mm256_movemask_pd(_mm256_cmp_pd(x, y, _CMP_GT_OQ)));
    };
    __m256d ea[3], eb[3], T[3];
    for (int k = 0; k < 3; ++k) {
      ea[k] = _mm256_set1_pd(a.half[k]);
      eb[k] = _mm256_loadu_pd(b.half[k] + o);
    }
    {
      __m256d d[3];
      for (int k = 0; k < 3; ++k) {
        d[k] = _mm256_sub_pd(_mm256_loadu_pd(b.center[k] + o), _mm256_set1_pd(a.center[k]));
      }
      for (int i = 0; i < 3; ++i) {
        T[i] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_set1_pd(A[3 * i]), d[0]),
                                           _mm256_mul_pd(_mm256_set1_pd(A[3 * i + 1]), d[1])),
                             _mm256_mul_pd(_mm256_set1_pd(A[3 * i + 2]), d[2]));
      }
    }
    const __m256d slack =
        _mm256_mul_pd(eps, _mm256_add_pd(_mm256_add_pd(abs(T[0]), abs(T[1])), abs(T[2])));
    __m256d R[3][3], AbsR[3][3];
    auto set = [&](int i, int j) {
      R[i][j] = _mm256_add_pd(
          _mm256_add_pd(
              _mm256_mul_pd(_mm256_set1_pd(A[3 * i]), _mm256_loadu_pd(b.axes[3 * j] + o)),
              _mm256_mul_pd(_mm256_set1_pd(A[3 * i + 1]), _mm256_loadu_pd(b.axes[3 * j + 1] + o))),
          _mm256_mul_pd(_mm256_set1_pd(A[3 * i + 2]), _mm256_loadu_pd(b.axes[3 * j + 2] + o)));
      AbsR[i][j] = _mm256_add_pd(abs(R[i][j]), eps);
    };
    auto face_a = [&](int i) {
      const __m256d rb = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(eb[0], AbsR[i][0]), _mm256_mul_pd(eb[1], AbsR[i][1])),
          _mm256_mul_pd(eb[2], AbsR[i][2]));
      return gt(abs(T[i]), _mm256_add_pd(_mm256_add_pd(ea[i], rb), slack));
    };
    auto face_b = [&](int j) {
      const __m256d s =
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(T[0], R[0][j]), _mm256_mul_pd(T[1], R[1][j])),
                        _mm256_mul_pd(T[2], R[2][j]));
      const __m256d ra = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(ea[0], AbsR[0][j]), _mm256_mul_pd(ea[1], AbsR[1][j])),
          _mm256_mul_pd(ea[2], AbsR[2][j]));
      return gt(abs(s), _mm256_add_pd(_mm256_add_pd(ra, eb[j]), slack));
    };
    auto edge = [&](int i, int j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const __m256d s =
          _mm256_sub_pd(_mm256_mul_pd(T[i2], R[i1][j]), _mm256_mul_pd(T[i1], R[i2][j]));
      const __m256d ra =
          _mm256_add_pd(_mm256_mul_pd(ea[i1], AbsR[i2][j]), _mm256_mul_pd(ea[i2], AbsR[i1][j]));
      const __m256d rb =
          _mm256_add_pd(_mm256_mul_pd(eb[j1], AbsR[i][j2]), _mm256_mul_pd(eb[j2], AbsR[i][j1]));
      return gt(abs(s), _mm256_add_pd(_mm256_add_pd(ra, rb), slack));
    };
    set(1, 0);
    set(2, 0);
    set(0, 1);
    set(0, 2);
    live &= ~edge(0, 0);
    if (live == 0) continue;
    set(2, 1);
    set(2, 2);
    live &= ~face_a(2);
    set(1, 1);
    set(1, 2);
    live &= ~face_a(1);
    live &= ~face_b(1);
    if (live == 0) continue;
    set(0, 0);
    live &= ~face_a(0);
    live &= ~face_b(0);
    live &= ~face_b(2);
    if (live == 0) continue;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (i != 0 || j != 0) live &= ~edge(i, j);
      }
    }
    out |= (live & 0xfu) << o;
  }
  return out;
}

#ifdef __clang__
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif  // CTAB_LANES_AVX512

// True if this CPU can run `kernel`.
inline bool LanesKernelSupported(LanesKernel kernel) {
  switch (kernel) {
    case LanesKernel::kScalar:
      return true;
    case LanesKernel::kAvx512:
#ifdef CTAB_LANES_AVX512
      return __builtin_cpu_supports("avx512f");
#else
      return false;
#endif
    case LanesKernel::kAvx2:
#ifdef CTAB_LANES_AVX512
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
  }
  return false;
}

// The fastest kernel this CPU supports.
inline LanesKernel BestLanesKernel() {
  if (LanesKernelSupported(LanesKernel::kAvx512)) return LanesKernel::kAvx512;
  if (LanesKernelSupported(LanesKernel::kAvx2)) return LanesKernel::kAvx2;
  return LanesKernel::kScalar;
}

// The functions of `kernel`. REQUIRES: LanesKernelSupported(kernel).
inline AabbLanesFn AabbLanesFor(LanesKernel kernel) {
#ifdef CTAB_LANES_AVX512
  if (kernel == LanesKernel::kAvx512) return &AabbLanesAvx512;
  if (kernel == LanesKernel::kAvx2) return &AabbLanesAvx2;
#endif
  (void)kernel;
  return &AabbLanesScalar;
}
inline ObbLanesFn ObbLanesFor(LanesKernel kernel) {
#ifdef CTAB_LANES_AVX512
  if (kernel == LanesKernel::kAvx512) return &ObbLanesAvx512;
  if (kernel == LanesKernel::kAvx2) return &ObbLanesAvx2;
#endif
  (void)kernel;
  return &ObbLanesScalar;
}

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_FAST_SAT_LANES_H_
