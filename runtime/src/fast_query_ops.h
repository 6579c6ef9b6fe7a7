// The mapping and index steps every fast query kernel is built from
// (fast_query.h says what they compute and why it equals the portable
// path), inline so each kernel, and query_bench's latency floor, compiles
// them into its own body. x86-64 with GCC or Clang only; the functions
// carry the AVX2/BMI2 target attribute, so a caller runs them only where
// CpuRunsFastQuery() is true.
#ifndef CTAB_RUNTIME_SRC_FAST_QUERY_OPS_H_
#define CTAB_RUNTIME_SRC_FAST_QUERY_OPS_H_

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>

#include <cstdint>

#include "runtime/src/fast_query.h"

#define CTAB_FAST_TARGET [[gnu::target("avx2,bmi2")]]

namespace ctab::rt {

// The cells of four coordinates p on axes with lanes min, max, scale, last
// (32-byte aligned; last 16-byte aligned): per lane the IEEE operations of
// AxisGrid::CellOf, (p - min) * scale truncated, then clamped to last.
// *in: the movemask of p in [min, max] (false for NaN). The one 4-lane
// form of the mapping, for MapCells and the multi-pair kernel.
CTAB_FAST_TARGET inline __m128i MapFour(__m256d p, const double* min, const double* max,
                                        const double* scale, const uint32_t* last,
                                        int* in) noexcept {
  const __m256d lo = _mm256_load_pd(min);
  *in = _mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(p, lo, _CMP_GE_OQ),
                                         _mm256_cmp_pd(p, _mm256_load_pd(max), _CMP_LE_OQ)));
  const __m128i c =
      _mm256_cvttpd_epi32(_mm256_mul_pd(_mm256_sub_pd(p, lo), _mm256_load_pd(scale)));
  return _mm_min_epu32(c, _mm_load_si128(reinterpret_cast<const __m128i*>(last)));
}

// The six cells of tcp (clamped; meaningless if false is returned), two
// per word: q[k] = c[2k] | c[2k+1] << 32. True iff every coordinate lies in
// [min, max] (false for NaN). Per axis the IEEE operations of
// AxisGrid::CellOf: p - min >= 0 inside the box, so truncation gives
// CellOf's "f <= 0 -> 0", and f <= cells (+ rounding) fits int32.
CTAB_FAST_TARGET inline bool MapCells(const FastPair& f, const double* tcp, uint64_t* q,
                                      __m128i* split = nullptr) noexcept {
  int ok0;
  const __m128i i0 = MapFour(_mm256_loadu_pd(tcp), f.min, f.max, f.scale, f.last, &ok0);
  // Axes 4 and 5: the same operations two lanes wide.
  const __m128d p1 = _mm_loadu_pd(tcp + 4);
  const __m128d lo1 = _mm_load_pd(f.min + 4);
  const __m128d ok1 = _mm_and_pd(_mm_cmp_pd(p1, lo1, _CMP_GE_OQ),
                                 _mm_cmp_pd(p1, _mm_load_pd(f.max + 4), _CMP_LE_OQ));
  const int ok = ok0 | _mm_movemask_pd(ok1) << 4;
  __m128i i1 = _mm_cvttpd_epi32(_mm_mul_pd(_mm_sub_pd(p1, lo1), _mm_load_pd(f.scale + 4)));
  i1 = _mm_min_epu32(i1, _mm_loadl_epi64(reinterpret_cast<const __m128i*>(f.last + 4)));
  q[0] = static_cast<uint64_t>(_mm_cvtsi128_si64(i0));
  q[1] = static_cast<uint64_t>(_mm_extract_epi64(i0, 1));
  q[2] = static_cast<uint64_t>(_mm_cvtsi128_si64(i1));
  if (split != nullptr) {
    // Lanes 0, 1: the cells of axes split0, split1 (4D), picked in
    // registers: through a stack copy the loads would wait on a failed
    // store forwarding.
    const __m256i all = _mm256_inserti128_si256(_mm256_castsi128_si256(i0), i1, 1);
    *split = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
        all, _mm256_castsi128_si256(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(f.split)))));
  }
  return ok == 0x3F;
}

// Sum of the six cells c0..c5 of a pair's 6D cell deposited at their
// masks (fast_query.h). pdep reads only the low popcount(mask) <= 10 bits
// of its source, so bits above a cell's (a neighbour lane) drop out.
[[gnu::target("bmi2")]] inline uint64_t DepositSix(const uint64_t* mask, uint64_t c0, uint64_t c1,
                                                   uint64_t c2, uint64_t c3, uint64_t c4,
                                                   uint64_t c5) noexcept {
  return _pdep_u64(c0, mask[0]) + _pdep_u64(c1, mask[1]) + _pdep_u64(c2, mask[2]) +
         _pdep_u64(c3, mask[3]) + _pdep_u64(c4, mask[4]) + _pdep_u64(c5, mask[5]);
}

// All ones if the fold reflects the cell (c1, robot a's y cell, in the
// upper half: bit fold_shift), else 0.
inline uint64_t FlipOf(uint32_t fold_shift, uint64_t c1) noexcept {
  return uint64_t{0} - ((c1 >> fold_shift) & 1);
}

// DepositSix and FlipOf for MapCells' packed cells q.
[[gnu::target("bmi2")]] inline uint64_t DepositedIndex(const FastPair& f,
                                                       const uint64_t* q) noexcept {
  return DepositSix(f.mask, q[0], q[0] >> 32, q[1], q[1] >> 32, q[2], q[2] >> 32);
}
inline uint64_t FlipMask(const FastPair& f, const uint64_t* q) noexcept {
  return FlipOf(f.fold_shift, q[0] >> 32);
}

// The folded bitmap index (or 4D key code) of mapped cells q.
CTAB_FAST_TARGET inline uint64_t FoldedIndex(const FastPair& f, const uint64_t* q) noexcept {
  return DepositedIndex(f, q) ^ (f.fold_xor & FlipMask(f, q));
}

}  // namespace ctab::rt

#endif  // x86-64
#endif  // CTAB_RUNTIME_SRC_FAST_QUERY_OPS_H_
