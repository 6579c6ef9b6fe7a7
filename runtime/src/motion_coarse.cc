// BuildCoarseMap (motion_coarse.h: what the map is and why it is
// conservative).
#include "runtime/src/motion_coarse.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <new>

#include "runtime/src/pair_lookup.h"

namespace ctab::rt {
namespace {

struct Marker {
  CoarseLevel* m;
  std::array<uint32_t, 6> cells{};  // unfolded fine counts

  // Sets every coarse cell meeting the fine box [lo, hi].
  void Mark(const uint32_t* lo, const uint32_t* hi) {
    uint32_t clo[6], chi[6], c[6];
    for (int j = 0; j < 6; ++j) {
      clo[j] = lo[j] >> m->shift[j];
      chi[j] = hi[j] >> m->shift[j];
      c[j] = clo[j];
    }
    while (true) {
      uint64_t i = 0;
      for (int j = 0; j < 6; ++j) i += uint64_t{c[j]} * m->stride[j];
      m->bits[i >> 6] |= uint64_t{1} << (i & 63);
      int j = 0;
      for (; j < 6; ++j) {  // odometer over the coarse box
        if (c[j] < chi[j]) {
          ++c[j];
          break;
        }
        c[j] = clo[j];
      }
      if (j == 6) return;
    }
  }
  // A folded pair's cells stand for their reflections too (FoldCell: y and
  // y' to top - y, top - y'). The grid counts are powers of two, so a
  // coarse cell's reflection is a coarse cell: Y -> C - 1 - Y on both axes.
  void Reflect() {
    const uint32_t cy = cells[1] >> m->shift[1], cy2 = cells[4] >> m->shift[4];
    const std::vector<uint64_t> folded = m->bits;
    for (uint64_t w = 0; w < folded.size(); ++w) {
      for (uint64_t b = folded[w]; b != 0; b &= b - 1) {
        const uint64_t i = w * 64 + static_cast<uint64_t>(std::countr_zero(b));
        const uint32_t y = static_cast<uint32_t>(i / m->stride[1] % cy);
        const uint32_t y2 = static_cast<uint32_t>(i / m->stride[4] % cy2);
        // Unsigned wrap-around: the sum is the reflected index.
        const uint64_t r = i + (uint64_t{cy - 1 - y} - y) * m->stride[1] +
                           (uint64_t{cy2 - 1 - y2} - y2) * m->stride[4];
        m->bits[r >> 6] |= uint64_t{1} << (r & 63);
      }
    }
  }
};

// Level with at most 2^max_bits coarse cells per axis.
bool BuildLevel(const PairView& p, int max_bits, CoarseBuild mode, CoarseLevel* out) noexcept {
  CoarseLevel m;
  std::array<uint32_t, 6> cells = p.axis_cells;
  if (p.folded) cells[1] = p.grid_y;
  uint64_t count = 1;
  for (int j = 5; j >= 0; --j) {
    const int b = Log2Exact(cells[j]);
    if (b < 0) return false;  // verified tables have powers of two
    m.shift[j] = std::max(0, b - max_bits);
    m.stride[j] = static_cast<uint32_t>(count);
    count *= cells[j] >> m.shift[j];
  }
  try {
    m.bits.assign((count + 63) / 64, 0);
  } catch (const std::bad_alloc&) {
    return false;
  }
  Marker mk{&m, cells};
  const bool reflect = p.folded && mode != CoarseBuild::kDropReflection;
  for (uint32_t k = 0; k < p.n; ++k) {
    uint32_t idx[kMaxMortonAxes] = {};
    p.space.Decode(p.codes[k], idx);
    uint32_t lo[6] = {}, hi[6] = {};
    for (int i = 0; i < p.space.axes(); ++i) {
      const int j = p.key_axes[i];
      const uint32_t ext = std::min<uint32_t>(uint32_t{1} << std::min(p.levels[k], uint8_t{31}),
                                              p.axis_cells[j]);
      lo[j] = idx[i];
      hi[j] = idx[i] + ext - 1;
    }
    if (p.dims == 6) {
      mk.Mark(lo, hi);
      continue;
    }
    // The payload as coarse split-axis cells: bit C of groups[R] is set if
    // some payload cell has coarse row R (4D: split0) and coarse column C
    // (4D: split1; 5D: split0, one row). At most 16 x 16.
    const int s0 = p.split0, s1 = p.dims == 4 ? p.split1 : p.split0;
    uint32_t groups[16] = {};
    auto add = [&](uint32_t row, uint32_t c_lo, uint32_t c_hi) {
      for (uint32_t c = c_lo >> m.shift[s1]; c <= c_hi >> m.shift[s1]; ++c) {
        groups[row >> m.shift[s0]] |= uint32_t{1} << c;
      }
    };
    if (p.dims == 5) {
      for (uint32_t e = p.interval_offsets[k]; e < p.interval_offsets[k + 1]; ++e) {
        add(0, IntervalEnd(p, e, 0), IntervalEnd(p, e, 1));
      }
    } else {
      const uint64_t id = SliceIdOf(p, k);
      for (uint32_t r = 0; r < p.slice_rows; ++r) {
        uint32_t c_lo = 1, c_hi = 0;  // the row's column range (empty: lo > hi)
        if (id < p.row_slice_count) {
          const uint64_t pos = (id * p.slice_rows + r) * static_cast<uint64_t>(p.row_field_bits);
          uint64_t v;
          std::memcpy(&v, p.row_slices + pos / 8, 8);
          v >>= pos % 8;
          c_lo = static_cast<uint32_t>(v) & p.row_end_mask;
          c_hi = static_cast<uint32_t>(v >> p.row_end_bits) & p.row_end_mask;
        } else {
          const uint64_t* w = p.slices + (id - p.row_slice_count) * p.words_per_slice;
          for (uint32_t col = 0; col < p.slice_cols; ++col) {
            const uint64_t bit = uint64_t{r} * p.slice_cols + col;
            if (!((w[bit / 64] >> (bit % 64)) & 1u)) continue;
            if (c_lo > c_hi) c_lo = col;
            c_hi = col;
          }
        }
        if (c_lo <= c_hi) add(r, c_lo, c_hi);
      }
    }
    // Each run of coarse columns of each coarse row, as one box.
    for (uint32_t R = 0; R < 16; ++R) {
      uint32_t g = groups[R];
      while (g != 0) {
        const int c0 = std::countr_zero(g);
        const int c1 = c0 + std::countr_one(g >> c0) - 1;
        g &= ~(((uint32_t{2} << c1) - 1) ^ ((uint32_t{1} << c0) - 1));
        if (p.dims == 4) lo[s0] = hi[s0] = R << m.shift[s0];
        lo[s1] = static_cast<uint32_t>(c0) << m.shift[s1];
        hi[s1] = static_cast<uint32_t>(c1) << m.shift[s1];
        mk.Mark(lo, hi);
      }
    }
  }
  if (reflect) {
    try {
      mk.Reflect();
    } catch (const std::bad_alloc&) {
      return false;
    }
  }
  *out = std::move(m);
  return true;
}

// The level above `fine`: each axis with more than one coarse cell halved.
bool Halve(const CoarseLevel& fine, CoarseLevel* out) noexcept {
  CoarseLevel m;
  uint32_t n_fine[6], n[6], half[6];
  uint64_t count = 1;
  for (int j = 5; j >= 0; --j) {
    n_fine[j] = (j == 0 ? static_cast<uint32_t>(fine.bits.size() * 64 / fine.stride[0])
                        : fine.stride[j - 1] / fine.stride[j]);
    half[j] = n_fine[j] > 1 ? 1 : 0;
    n[j] = n_fine[j] >> half[j];
    m.shift[j] = fine.shift[j] + static_cast<int>(half[j]);
    m.stride[j] = static_cast<uint32_t>(count);
    count *= n[j];
  }
  try {
    m.bits.assign((count + 63) / 64, 0);
  } catch (const std::bad_alloc&) {
    return false;
  }
  // Every fine cell in bit order (axis 5 fastest), its coarse index o
  // kept by an odometer.
  uint32_t c[6] = {};
  uint64_t o = 0;
  const uint64_t fine_count = uint64_t{fine.stride[0]} * n_fine[0];
  for (uint64_t i = 0; i < fine_count; ++i) {
    if ((fine.bits[i >> 6] >> (i & 63)) & 1u) m.bits[o >> 6] |= uint64_t{1} << (o & 63);
    for (int j = 5; j >= 0; --j) {
      const uint32_t before = c[j] >> half[j];
      if (++c[j] < n_fine[j]) {
        o += uint64_t{(c[j] >> half[j]) - before} * m.stride[j];
        break;
      }
      c[j] = 0;
      o -= uint64_t{before} * m.stride[j];
    }
  }
  *out = std::move(m);
  return true;
}

// CoarseMap::clearance of level m: the Chebyshev distance D to the nearest
// set cell (cells outside the grid do not count), by one pass per axis of
// D(x) = min over the line's y of max(|x_j - y_j|, D(y)) (the L-infinity
// distance transform is separable), then r = D - 1. The bits past the last
// cell (bits.size() is rounded up to 64) are never read. cells: the
// pair's unfolded fine counts.
bool BuildClearance(const CoarseLevel& m, const std::array<uint32_t, 6>& cells, CoarseBuild mode,
                    std::vector<int8_t>* out) noexcept {
  std::array<uint32_t, 6> n{};
  for (int j = 0; j < 6; ++j) {
    n[j] = std::max<uint32_t>(1, cells[j] >> m.shift[j]);
    if (n[j] > 16) return false;  // not a level of this map
  }
  for (int j = 0; j < 5; ++j) {
    if (m.stride[j] != m.stride[j + 1] * n[j + 1]) return false;
  }
  const uint64_t count = uint64_t{m.stride[0]} * n[0];
  std::vector<uint8_t> d;
  try {
    d.resize(count);
    out->resize(count);
  } catch (const std::bad_alloc&) {
    return false;
  }
  for (uint64_t i = 0; i < count; ++i) d[i] = ((m.bits[i >> 6] >> (i & 63)) & 1u) ? 0 : 128;
  uint8_t line[16], res[16];
  for (int j = 0; j < 6; ++j) {
    const uint64_t st = m.stride[j];
    for (uint64_t base = 0; base < count; ++base) {
      if ((base / st) % n[j] != 0) continue;  // one line per cell with index 0 on axis j
      for (uint32_t x = 0; x < n[j]; ++x) line[x] = d[base + x * st];
      for (uint32_t x = 0; x < n[j]; ++x) {
        uint8_t best = 128;
        for (uint32_t y = 0; y < n[j]; ++y) {
          const uint8_t dist = static_cast<uint8_t>(x > y ? x - y : y - x);
          best = std::min(best, std::max(dist, line[y]));
        }
        res[x] = best;
      }
      for (uint32_t x = 0; x < n[j]; ++x) d[base + x * st] = res[x];
    }
  }
  const int extra = mode == CoarseBuild::kClearanceOneTooFar ? 1 : 0;
  for (uint64_t i = 0; i < count; ++i) {
    (*out)[i] = static_cast<int8_t>(d[i] == 0 ? -1 : std::min(127, d[i] - 1 + extra));
  }
  return true;
}

}  // namespace

bool BuildCoarseMap(const PairView& p, CoarseMap* out, CoarseBuild mode) noexcept {
  CoarseMap m;
  m.levels = kCoarseLevels;
  if (!BuildLevel(p, kCoarseLevels, mode, &m.level[kCoarseLevels - 1])) return false;
  for (int l = kCoarseLevels - 2; l >= 0; --l) {
    if (!Halve(m.level[l + 1], &m.level[l])) return false;
  }
  std::array<uint32_t, 6> cells = p.axis_cells;
  if (p.folded) cells[1] = p.grid_y;
  if (!BuildClearance(m.level[kClearanceLevel], cells, mode, &m.clearance)) return false;
  m.cells = cells;
  // Levels are coarsest first, so the ones worth a jump are a prefix.
  while (m.jump_levels < m.levels) {
    const CoarseLevel& l = m.level[m.jump_levels];
    bool wide = true;
    for (int j = 0; j < 6; ++j) {
      wide &= (uint32_t{1} << l.shift[j]) >= std::min<uint32_t>(kMinJumpCells, cells[j]);
    }
    if (!wide) break;
    ++m.jump_levels;
  }
  *out = std::move(m);
  return true;
}

}  // namespace ctab::rt
