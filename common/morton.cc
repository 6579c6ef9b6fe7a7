#include "common/morton.h"

#include <algorithm>
#include <cassert>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace ctab {

int Log2Exact(uint32_t n) {
  if (n == 0 || (n & (n - 1)) != 0) return -1;
  int l = 0;
  while ((1u << l) != n) ++l;
  return l;
}

MortonSpace::MortonSpace(int axes, const std::array<int, kMaxMortonAxes>& bits)
    : axes_(axes), bits_(bits) {
  assert(axes >= 1 && axes <= kMaxMortonAxes);
  for (int j = 0; j < axes_; ++j) {
    assert(bits_[j] >= 0 && bits_[j] <= kMaxAxisBits);
    max_bits_ = std::max(max_bits_, bits_[j]);
    total_bits_ += bits_[j];
  }
  for (int j = axes_; j < kMaxMortonAxes; ++j) bits_[j] = 0;
  // Walk the code from its least significant bit: level 0 first, and within
  // a level the last axis first (axis 0 is the most significant of a level).
  int pos = 0;
  for (int l = 0; l < max_bits_; ++l) {
    for (int j = axes_ - 1; j >= 0; --j) {
      if (l < bits_[j]) masks_[j] |= uint64_t{1} << pos++;
    }
  }
  assert(pos == total_bits_);
  for (int l = 0; l <= kMaxAxisBits + 1; ++l) {
    int s = 0;
    for (int j = 0; j < axes_; ++j) s += std::min(l, bits_[j]);
    span_bits_[l] = s;
  }
}

uint64_t MortonSpace::EncodePortable(const uint32_t* index) const {
  uint64_t code = 0;
  for (int l = max_bits_ - 1; l >= 0; --l) {
    for (int j = 0; j < axes_; ++j) {
      if (l < bits_[j]) code = (code << 1) | ((index[j] >> l) & 1u);
    }
  }
  return code;
}

void MortonSpace::DecodePortable(uint64_t code, uint32_t* index) const {
  for (int j = 0; j < axes_; ++j) index[j] = 0;
  int pos = total_bits_;
  for (int l = max_bits_ - 1; l >= 0; --l) {
    for (int j = 0; j < axes_; ++j) {
      if (l < bits_[j]) {
        --pos;
        index[j] |= static_cast<uint32_t>((code >> pos) & 1u) << l;
      }
    }
  }
}

#if defined(__x86_64__)
const bool kCpuHasBmi2 = __builtin_cpu_supports("bmi2");

__attribute__((target("bmi2"))) uint64_t MortonSpace::EncodeBmi2(const uint32_t* index) const {
  uint64_t code = 0;
  for (int j = 0; j < axes_; ++j) code |= _pdep_u64(index[j], masks_[j]);
  return code;
}

__attribute__((target("bmi2"))) void MortonSpace::DecodeBmi2(uint64_t code,
                                                            uint32_t* index) const {
  for (int j = 0; j < axes_; ++j) index[j] = static_cast<uint32_t>(_pext_u64(code, masks_[j]));
}
#else
const bool kCpuHasBmi2 = false;
uint64_t MortonSpace::EncodeBmi2(const uint32_t* index) const { return EncodePortable(index); }
void MortonSpace::DecodeBmi2(uint64_t code, uint32_t* index) const { DecodePortable(code, index); }
#endif

}  // namespace ctab
