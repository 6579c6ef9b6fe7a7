// How monotonic a pair's collision set is (the assumption behind the 5D and
// 4D layouts: paper Sections IV-C, IV-D and Table I), measured on the dense
// 6D collision bitmap, plus the bitmap's compressed size as a lower-bound
// yardstick for the stored layouts.
//
// The bitmap is decoded from any PairTable (6D, 5D or 4D, folded or not), so
// it also serves to check that layouts mark the same cells.
#ifndef CTAB_BUILDER_REPORT_MONOTONICITY_H_
#define CTAB_BUILDER_REPORT_MONOTONICITY_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

// A dense bitmap over the pair's full (unfolded) 6D cell space. Cell
// (i0..i5) is bit Index(i) with axis 5 varying fastest:
// Index = ((((i0 * n1 + i1) * n2 + i2) * n3 + i3) * n4 + i4) * n5 + i5.
struct PairBitmap {
  std::array<uint32_t, 6> n{};
  std::vector<uint64_t> words;

  uint64_t cell_count() const;
  uint64_t Index(const std::array<uint32_t, 6>& i) const;
  bool Get(const std::array<uint32_t, 6>& i) const {
    const uint64_t k = Index(i);
    return (words[k >> 6] >> (k & 63)) & 1;
  }
  void Set(uint64_t k) { words[k >> 6] |= uint64_t{1} << (k & 63); }
  uint64_t Popcount() const;
  bool operator==(const PairBitmap&) const = default;
};

// Every cell `pair` marks colliding, unfolded (a folded pair's stored cells
// and their mirror images). Fails with kInvalidArgument on an inconsistent
// pair (grid counts not powers of two, payload arrays of the wrong size) or
// when the bitmap would exceed 2^33 cells (1 GiB).
Result<PairBitmap> DecodePairBitmap(const PairTable& pair);

struct MonotonicityStats {
  uint64_t colliding_cells = 0;
  // Per 6D axis: 1D lines along it (all other five indices fixed) that hold
  // at least one colliding cell, and those with more than one interval.
  std::array<uint64_t, 6> lines_nonempty{};
  std::array<uint64_t, 6> lines_multi{};
  // 2D slices over (a.z, b.z) and (a.y, b.y): non-empty ones, and those that
  // are not orthogonally convex (some row or column has > 1 interval).
  uint64_t zz_slices_nonempty = 0, zz_slices_nonconvex = 0;
  uint64_t yy_slices_nonempty = 0, yy_slices_nonconvex = 0;
};

// Thread-safe; runs in O(6 * cells) bit reads.
MonotonicityStats MeasureMonotonicity(const PairBitmap& bitmap);

// The cells a.y < n1 / 2 (the half a folded table stores), or all of them,
// packed LSB-first in Index order: the input of the compression yardstick.
std::string PackBitmap(const PairBitmap& bitmap, bool half_only);



}  // namespace ctab

#endif  // CTAB_BUILDER_REPORT_MONOTONICITY_H_
