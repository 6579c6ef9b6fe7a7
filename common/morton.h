// Morton location codes over a key space of k axes (k = 1..6) whose cell
// counts are powers of two, possibly different per axis.
//
// Bit order (normative; schemas/table_format.md repeats it):
//   Axis j has b_j = log2(n_j) bits. Let B = max_j b_j. The code is built
//   from the most significant level down: for level l = B-1, ..., 0 and, within
//   a level, for axis j = 0, 1, ..., k-1 (axis 0 most significant), bit l of
//   index_j is appended if l < b_j. An axis with fewer bits therefore takes
//   part only in the lowest b_j levels; no bit is wasted and the code has
//   exactly sum_j b_j bits (at most 60 for six axes of 1024 cells).
//
// Consequences used by the builder and the query engine:
//   - A quadtree node at level l (l = 0 is a single cell) is the set of cells
//     that share the code bits above the lowest S(l) = sum_j min(l, b_j)
//     bits. It is a box of min(2^l, n_j) cells along axis j, and it covers
//     the contiguous code range [base, base + 2^S(l)).
//   - The children of a level-(l+1) node are 2^m(l) level-l nodes with
//     m(l) = #{j : b_j > l}; condensation replaces them by their parent when
//     all are present (and carry the same payload).
//   - Sorting codes sorts cells in Z order; nodes never overlap after
//     condensation, so a query finds the last node with base <= code and
//     checks code - base < 2^S(level).
#ifndef CTAB_COMMON_MORTON_H_
#define CTAB_COMMON_MORTON_H_

#include <array>
#include <cstdint>

namespace ctab {

inline constexpr int kMaxMortonAxes = 6;
inline constexpr int kMaxAxisBits = 10;  // 1024 cells per axis: 6 * 10 = 60 bits fit in 64

// Whether this CPU has BMI2, read once at static initialisation.
extern const bool kCpuHasBmi2;

class MortonSpace {
 public:
  MortonSpace() = default;
  // REQUIRES: 1 <= axes <= 6, 0 <= bits[j] <= 10.
  MortonSpace(int axes, const std::array<int, kMaxMortonAxes>& bits);

  int axes() const { return axes_; }
  int bits(int axis) const { return bits_[axis]; }
  int total_bits() const { return total_bits_; }
  int max_level() const { return max_bits_; }  // the root's level
  // Positions of axis j's bits in the code, as a mask (for pdep/pext).
  uint64_t mask(int axis) const { return masks_[axis]; }
  // Number of low code bits a level-l node spans: S(l).
  int span_bits(int level) const { return span_bits_[level]; }
  // Number of children of a level-(l+1) node is 1 << child_bits(l).
  int child_bits(int level) const { return span_bits_[level + 1] - span_bits_[level]; }

  // Portable encode/decode (loop over bits). Always available.
  uint64_t EncodePortable(const uint32_t* index) const;
  void DecodePortable(uint64_t code, uint32_t* index) const;
  // BMI2 pdep/pext. REQUIRES: HasBmi2() (the CPU supports BMI2).
  uint64_t EncodeBmi2(const uint32_t* index) const;
  void DecodeBmi2(uint64_t code, uint32_t* index) const;
  // pdep/pext when the CPU has BMI2 (checked once at start-up), else portable.
  uint64_t Encode(const uint32_t* index) const {
    return kCpuHasBmi2 ? EncodeBmi2(index) : EncodePortable(index);
  }
  void Decode(uint64_t code, uint32_t* index) const {
    if (kCpuHasBmi2) DecodeBmi2(code, index); else DecodePortable(code, index);
  }
  static bool HasBmi2() { return kCpuHasBmi2; }

 private:
  int axes_ = 0;
  int total_bits_ = 0;
  int max_bits_ = 0;
  std::array<int, kMaxMortonAxes> bits_{};
  std::array<uint64_t, kMaxMortonAxes> masks_{};
  std::array<int, kMaxAxisBits + 2> span_bits_{};
};

// log2 of a power of two; -1 if n is not a power of two >= 1.
int Log2Exact(uint32_t n);

}  // namespace ctab

#endif  // CTAB_COMMON_MORTON_H_
