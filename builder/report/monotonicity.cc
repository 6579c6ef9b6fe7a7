// Decodes a PairTable into its dense 6D bitmap and measures monotonicity on
// it. Decodes what the layout builders write (common/format/table_content.h
// is the contract).
#include "builder/report/monotonicity.h"

#include <bit>
#include <cstdio>
#include <cstdlib>

#include "common/morton.h"

namespace ctab {

uint64_t PairBitmap::cell_count() const {
  uint64_t c = 1;
  for (uint32_t v : n) c *= v;
  return c;
}

uint64_t PairBitmap::Index(const std::array<uint32_t, 6>& i) const {
  uint64_t k = 0;
  for (int a = 0; a < 6; ++a) k = k * n[a] + i[a];
  return k;
}

uint64_t PairBitmap::Popcount() const {
  uint64_t c = 0;
  for (uint64_t w : words) c += static_cast<uint64_t>(std::popcount(w));
  return c;
}

namespace {

// 2^33 cells = 1 GiB of bitmap: more than any grid this tool is meant for
// (two_delta_fine has 2^30) and still within a workstation's memory.
constexpr uint64_t kMaxBitmapCells = uint64_t{1} << 33;

}  // namespace

Result<PairBitmap> DecodePairBitmap(const PairTable& pair) {
  const int dims = pair.key_dims();
  if (dims != 4 && dims != 5 && dims != 6) return Status::InvalidArgument("unknown layout");
  std::array<bool, 6> is_split{};
  std::array<int, 2> split{-1, -1};
  for (int s = 0; s < 6 - dims; ++s) {
    if (pair.split[s] > 5 || is_split[pair.split[s]]) {
      return Status::InvalidArgument("bad split axes");
    }
    split[s] = pair.split[s];
    is_split[pair.split[s]] = true;
  }
  std::array<int, 6> key_axis{};
  std::array<int, kMaxMortonAxes> bits{};
  int k = 0;
  for (int a = 0; a < 6; ++a) {
    const int b = Log2Exact(pair.axis_cells[a]);
    if (b < 0 || b > kMaxAxisBits) return Status::InvalidArgument("axis cells not a power of two");
    if (!is_split[a]) {
      key_axis[k] = a;
      bits[k] = b;
      ++k;
    }
  }
  const MortonSpace space(dims, bits);
  const size_t nodes = pair.codes.size();
  if (pair.levels.size() != nodes) return Status::InvalidArgument("levels size");
  if (dims == 5 && (pair.interval_offsets.size() != nodes + 1 ||
                    pair.interval_offsets.back() != pair.intervals.size())) {
    return Status::InvalidArgument("interval offsets size");
  }
  const uint64_t slice_bits = uint64_t{pair.slice_rows} * pair.slice_cols;
  const uint64_t slice_words = (slice_bits + 63) / 64;
  if (dims == 4) {
    if (pair.slice_of_node.size() != nodes || pair.slice_rows != pair.axis_cells[split[0]] ||
        pair.slice_cols != pair.axis_cells[split[1]]) {
      return Status::InvalidArgument("slice shape");
    }
    for (uint32_t s : pair.slice_of_node) {
      if (s >= pair.slice_count()) return Status::InvalidArgument("slice id out of range");
    }
  }

  PairBitmap out;
  out.n = pair.axis_cells;
  if (pair.folded) out.n[1] *= 2;
  if (out.cell_count() > kMaxBitmapCells) return Status::InvalidArgument("bitmap too large");
  out.words.assign((out.cell_count() + 63) / 64, 0);
  const uint32_t ny = out.n[1];

  auto mark = [&](std::array<uint32_t, 6> c) {
    out.Set(out.Index(c));
    if (pair.folded) {
      c[1] = ny - 1 - c[1];
      c[4] = out.n[4] - 1 - c[4];
      out.Set(out.Index(c));
    }
  };

  for (size_t node = 0; node < nodes; ++node) {
    uint32_t base[kMaxMortonAxes] = {};
    space.Decode(pair.codes[node], base);
    const int level = pair.levels[node];
    std::array<uint32_t, 6> extent{};
    for (int j = 0; j < dims; ++j) {
      extent[j] =
          std::min<uint32_t>(uint32_t{1} << std::min(level, 20), pair.axis_cells[key_axis[j]]);
      if (base[j] + extent[j] > pair.axis_cells[key_axis[j]]) {
        return Status::InvalidArgument("node outside the key space");
      }
    }
    std::array<uint32_t, 6> off{};  // odometer over the node's box
    while (true) {
      std::array<uint32_t, 6> c{};
      for (int j = 0; j < dims; ++j) c[key_axis[j]] = base[j] + off[j];
      if (dims == 6) {
        mark(c);
      } else if (dims == 5) {
        for (uint32_t q = pair.interval_offsets[node]; q < pair.interval_offsets[node + 1]; ++q) {
          const CellInterval& iv = pair.intervals[q];
          if (iv.first > iv.last || iv.last >= pair.axis_cells[split[0]]) {
            return Status::InvalidArgument("interval out of range");
          }
          for (uint32_t v = iv.first; v <= iv.last; ++v) {
            c[split[0]] = v;
            mark(c);
          }
        }
      } else {
        const uint64_t* sw = &pair.slice_words[pair.slice_of_node[node] * slice_words];
        for (uint64_t w = 0; w < slice_words; ++w) {
          for (uint64_t b = sw[w]; b != 0; b &= b - 1) {
            const uint64_t bit = w * 64 + static_cast<uint64_t>(std::countr_zero(b));
            if (bit >= slice_bits) break;
            c[split[0]] = static_cast<uint32_t>(bit / pair.slice_cols);
            c[split[1]] = static_cast<uint32_t>(bit % pair.slice_cols);
            mark(c);
          }
        }
      }
      int j = 0;
      for (; j < dims; ++j) {
        if (++off[j] < extent[j]) break;
        off[j] = 0;
      }
      if (j == dims) break;
    }
  }
  return out;
}

namespace {

std::array<uint64_t, 6> Strides(const PairBitmap& b) {
  std::array<uint64_t, 6> s{};
  uint64_t v = 1;
  for (int a = 5; a >= 0; --a) {
    s[a] = v;
    v *= b.n[a];
  }
  return s;
}

inline bool Bit(const PairBitmap& b, uint64_t k) { return (b.words[k >> 6] >> (k & 63)) & 1; }

// Number of runs of set bits along a line of `len` cells from `start`.
inline uint32_t Runs(const PairBitmap& b, uint64_t start, uint64_t stride, uint32_t len) {
  uint32_t runs = 0;
  bool prev = false;
  for (uint32_t v = 0; v < len; ++v) {
    const bool cur = Bit(b, start + v * stride);
    runs += cur && !prev;
    prev = cur;
  }
  return runs;
}

// Slice over axes (p, q): non-empty / not orthogonally convex counts.
void SliceStats(const PairBitmap& b, int p, int q, uint64_t* nonempty, uint64_t* nonconvex) {
  const std::array<uint64_t, 6> st = Strides(b);
  std::array<int, 4> other{};
  int k = 0;
  for (int a = 0; a < 6; ++a) {
    if (a != p && a != q) other[k++] = a;
  }
  std::array<uint32_t, 4> i{};
  while (true) {
    uint64_t base = 0;
    for (int j = 0; j < 4; ++j) base += i[j] * st[other[j]];
    bool any = false, multi = false;
    for (uint32_t r = 0; r < b.n[p] && !multi; ++r) {
      const uint32_t runs = Runs(b, base + r * st[p], st[q], b.n[q]);
      any |= runs > 0;
      multi |= runs > 1;
    }
    if (any) {
      for (uint32_t c = 0; c < b.n[q] && !multi; ++c) {
        multi |= Runs(b, base + c * st[q], st[p], b.n[p]) > 1;
      }
    }
    *nonempty += any;
    *nonconvex += any && multi;
    int j = 0;
    for (; j < 4; ++j) {
      if (++i[j] < b.n[other[j]]) break;
      i[j] = 0;
    }
    if (j == 4) break;
  }
}

}  // namespace

MonotonicityStats MeasureMonotonicity(const PairBitmap& b) {
  MonotonicityStats m;
  m.colliding_cells = b.Popcount();
  if (m.colliding_cells == 0) return m;
  const std::array<uint64_t, 6> st = Strides(b);
  const uint64_t cells = b.cell_count();
  for (int a = 0; a < 6; ++a) {
    // Line starts: every cell index whose coordinate on axis a is 0.
    const uint64_t block = st[a] * b.n[a];
    for (uint64_t hi = 0; hi < cells; hi += block) {
      for (uint64_t lo = 0; lo < st[a]; ++lo) {
        const uint32_t runs = Runs(b, hi + lo, st[a], b.n[a]);
        m.lines_nonempty[a] += runs > 0;
        m.lines_multi[a] += runs > 1;
      }
    }
  }
  SliceStats(b, 2, 5, &m.zz_slices_nonempty, &m.zz_slices_nonconvex);
  SliceStats(b, 1, 4, &m.yy_slices_nonempty, &m.yy_slices_nonconvex);
  return m;
}

std::string PackBitmap(const PairBitmap& b, bool half_only) {
  // With axis 0 slowest, the a.y < n1/2 half is not contiguous: copy bits
  // of each (i0, i1 < n1/2) block of n2..n5 cells.
  const uint64_t inner = b.cell_count() / (uint64_t{b.n[0]} * b.n[1]);
  const uint32_t rows = half_only ? b.n[1] / 2 : b.n[1];
  std::string out((uint64_t{b.n[0]} * rows * inner + 7) / 8, '\0');
  uint64_t o = 0;
  for (uint32_t i0 = 0; i0 < b.n[0]; ++i0) {
    for (uint32_t i1 = 0; i1 < rows; ++i1) {
      const uint64_t base = (uint64_t{i0} * b.n[1] + i1) * inner;
      for (uint64_t k = 0; k < inner; ++k, ++o) {
        if (Bit(b, base + k)) out[o >> 3] = static_cast<char>(out[o >> 3] | (1 << (o & 7)));
      }
    }
  }
  return out;
}

}  // namespace ctab
