#include "runtime/src/table.h"

#include <cmath>
#include <new>

#include "ctab/ctab.h"
#include "runtime/src/pair_lookup.h"

namespace ctab::rt {

int Table::OpenFile(const std::string& path, std::unique_ptr<Table>* out, std::string* detail) {
  std::unique_ptr<Table> t(new (std::nothrow) Table());
  if (t == nullptr) return CTAB_E_NOMEM;
  int rc = t->bytes_.OpenFile(path, detail);
  if (rc == 0) rc = t->Init(detail);
  if (rc != 0) {
    if (rc != CTAB_E_IO && rc != CTAB_E_NOMEM) *detail = path + ": " + *detail;
    return rc;
  }
  *out = std::move(t);
  return 0;
}

int Table::OpenMemory(const void* data, size_t size, std::unique_ptr<Table>* out,
                      std::string* detail) {
  std::unique_ptr<Table> t(new (std::nothrow) Table());
  if (t == nullptr) return CTAB_E_NOMEM;
  int rc = t->bytes_.CopyFrom(data, size, detail);
  if (rc == 0) rc = t->Init(detail);
  if (rc != 0) return rc;
  *out = std::move(t);
  return 0;
}

int Table::Init(std::string* detail) {
  return ParseTable(bytes_.data(), bytes_.size(), &view_, detail);
}

int Table::CellsOf(const double* tcp, uint32_t* cells) const noexcept {
  bool invalid = false, outside = false;
  const size_t robots = view_.robots.size();
  for (size_t r = 0; r < robots; ++r) {
    const RobotView& rv = view_.robots[r];
    for (int i = 0; i < 3; ++i) {
      const double p = tcp[3 * r + i];
      if (!std::isfinite(p)) {
        invalid = true;
      } else if (!rv.axis[i].Contains(p)) {
        outside = true;
      } else {
        cells[3 * r + i] = rv.axis[i].CellOf(p);
      }
    }
  }
  return invalid ? CTAB_E_INVALID : outside ? CTAB_E_OUTSIDE : 0;
}

int Table::Query(const double* tcp, uint64_t* pairs) const noexcept {
  if (pairs != nullptr) *pairs = 0;
  if (tcp == nullptr) return CTAB_E_INVALID;
  uint32_t cells[3 * format::kMaxRobots];
  const int rc = CellsOf(tcp, cells);
  if (rc != 0) return rc;
  uint64_t mask = 0;
  const size_t n = view_.pairs.size();
  for (size_t k = 0; k < n; ++k) {
    const PairView& p = view_.pairs[k];
    uint32_t c[6];
    std::memcpy(c, cells + 3 * p.robot_a, 3 * sizeof(uint32_t));
    std::memcpy(c + 3, cells + 3 * p.robot_b, 3 * sizeof(uint32_t));
    if (CellCollides(p, c)) {
      mask |= uint64_t{1} << k;
      if (pairs == nullptr) break;  // the answer is known; the mask is not wanted
    }
  }
  if (pairs != nullptr) *pairs = mask;
  return mask != 0 ? CTAB_COLLISION : CTAB_FREE;
}

int Table::QueryBatch(size_t n, const double* tcp, int* results, uint64_t* pairs) const noexcept {
  if (results == nullptr || (n > 0 && tcp == nullptr)) return CTAB_E_INVALID;
  const size_t stride = 3 * view_.robots.size();
  // Software pipeline: compute the key codes of a block of queries and
  // prefetch the directory bucket and the first candidate code of each, then
  // finish the searches. Independent queries overlap their cache misses.
  constexpr size_t kBlock = 16;  // enough misses in flight to cover DRAM latency
  if (view_.pairs.size() != 1) {
    for (size_t i = 0; i < n; ++i) {
      results[i] = Query(tcp + i * stride, pairs != nullptr ? pairs + i : nullptr);
    }
    return 0;
  }
  const PairView& p = view_.pairs[0];
  uint32_t cell[kBlock][6];
  uint64_t code[kBlock];
  int rc[kBlock];
  for (size_t b = 0; b < n; b += kBlock) {
    const size_t m = n - b < kBlock ? n - b : kBlock;
    for (size_t j = 0; j < m; ++j) {
      uint32_t cells[3 * format::kMaxRobots];
      rc[j] = CellsOf(tcp + (b + j) * stride, cells);
      if (rc[j] != 0) continue;
      std::memcpy(cell[j], cells + 3 * p.robot_a, 3 * sizeof(uint32_t));
      std::memcpy(cell[j] + 3, cells + 3 * p.robot_b, 3 * sizeof(uint32_t));
      FoldCell(p, cell[j]);
      code[j] = KeyCode(p, cell[j]);
      __builtin_prefetch(&p.dir[code[j] >> p.dir_shift]);
    }
    for (size_t j = 0; j < m; ++j) {
      if (rc[j] != 0) continue;
      const uint32_t lo = p.dir[code[j] >> p.dir_shift];
      if (lo < p.n) __builtin_prefetch(p.codes + lo);
    }
    for (size_t j = 0; j < m; ++j) {
      int r = rc[j];
      if (r == 0) {
        const int64_t k = FindNode(p, code[j]);
        r = (k >= 0 && NodeCollides(p, k, cell[j])) ? CTAB_COLLISION : CTAB_FREE;
      }
      results[b + j] = r;
      if (pairs != nullptr) pairs[b + j] = r == CTAB_COLLISION ? 1 : 0;
    }
  }
  return 0;
}

}  // namespace ctab::rt
