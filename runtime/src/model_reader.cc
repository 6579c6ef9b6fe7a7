#include "runtime/src/model_reader.h"

#include <cmath>
#include <vector>

#include "common/format/table_format.h"
#include "common/le_coding.h"
#include "common/model/table_model.h"
#include "ctab/ctab.h"

namespace ctab::rt {
namespace {

namespace fmt = ::ctab::format;

// A bounds-checked cursor over the section: every read first checks that
// the bytes are there.
class Cursor {
 public:
  Cursor(const uint8_t* d, uint64_t n) : d_(d), n_(n) {}
  bool U32(uint32_t* v) {
    if (n_ - at_ < 4 || at_ > n_) return false;
    *v = LoadU32(d_ + at_);
    at_ += 4;
    return true;
  }
  bool F64(double* v) {
    if (n_ - at_ < 8 || at_ > n_) return false;
    *v = LoadF64(d_ + at_);
    at_ += 8;
    return true;
  }
  bool Done() const { return at_ == n_; }

 private:
  const uint8_t* d_;
  uint64_t n_;
  uint64_t at_ = 0;
};

}  // namespace

int ParseModelSection(const uint8_t* data, uint64_t size, TableView* view, std::string* detail) {
  auto fail = [detail](const std::string& why) {
    *detail = "MODEL: " + why;
    return CTAB_E_CORRUPT;
  };
  Cursor c(data, size);
  uint32_t kind = 0, robots = 0, flags = 0, listed = 0;
  if (!c.U32(&kind) || !c.U32(&robots) || !c.U32(&flags) || !c.U32(&listed)) {
    return fail("section too small");
  }
  if (kind != fmt::kModelDelta3Cell) return fail("unknown model kind " + std::to_string(kind));
  if (robots != view->robots.size()) return fail("robot count differs from META");
  if ((flags & ~fmt::kModelPairsAuto) != 0) return fail("reserved flag bits set");
  // Each listed pair takes 8 bytes; a count the section cannot hold is
  // refused before anything is reserved for it.
  if (listed > size / 8) return fail("listed pair count exceeds the section");
  CellModel m;
  m.pairs_auto = (flags & fmt::kModelPairsAuto) != 0;
  for (uint32_t r = 0; r < robots; ++r) {
    ModelRobot mr;
    uint32_t robot_kind = 0, tools = 0;
    if (!c.U32(&robot_kind) || !c.U32(&tools)) return fail("truncated robot record");
    if (robot_kind != fmt::kModelRobotDelta3) return fail("unknown robot kind");
    if (tools > fmt::kMaxModelTools) return fail("more than 8 tools");
    double* geometry[6] = {&mr.base_radius,  &mr.upper_arm,       &mr.lower_arm,
                           &mr.plate_radius, &mr.lower_arm_width, &mr.rod_radius};
    for (double* g : geometry) {
      if (!c.F64(g)) return fail("truncated robot record");
    }
    for (double& v : mr.position) {
      if (!c.F64(&v)) return fail("truncated robot record");
    }
    if (!c.F64(&mr.yaw)) return fail("truncated robot record");
    for (uint32_t t = 0; t < tools; ++t) {
      ModelTool tool;
      for (double& v : tool.center) {
        if (!c.F64(&v)) return fail("truncated tool record");
      }
      for (double& v : tool.half_extents) {
        if (!c.F64(&v)) return fail("truncated tool record");
      }
      mr.tools.push_back(tool);
    }
    m.robots.push_back(std::move(mr));
  }
  for (uint32_t k = 0; k < listed; ++k) {
    std::array<uint32_t, 2> p{};
    if (!c.U32(&p[0]) || !c.U32(&p[1])) return fail("truncated pair list");
    m.listed_pairs.push_back(p);
  }
  if (!c.Done()) return fail("bytes after the last record");
  const std::string error = ModelError(m, view->robots.size());
  if (!error.empty()) return fail(error);
  if (!m.pairs_auto) {
    // An explicit list is exactly the pairs a table holds.
    if (m.listed_pairs.size() != view->pairs.size()) return fail("listed pairs differ from the table's");
    for (size_t k = 0; k < view->pairs.size(); ++k) {
      if (m.listed_pairs[k][0] != view->pairs[k].robot_a ||
          m.listed_pairs[k][1] != view->pairs[k].robot_b) {
        return fail("listed pairs differ from the table's");
      }
    }
  }
  std::vector<RobotInfo> infos;
  for (const RobotView& rv : view->robots) infos.push_back({rv.name, rv.workspace_min, rv.workspace_max});
  if (ConfigHash(ConfigOfModel(view->cell, infos, view->grid, m)) != view->config_hash) {
    return fail("the model does not hash to META's config hash");
  }
  view->model = std::move(m);
  return 0;
}

int ParseCellBoundsSection(const uint8_t* data, uint64_t size, TableView* view,
                           std::string* detail) {
  auto fail = [detail](const std::string& why) {
    *detail = "CELL_BOUNDS: " + why;
    return CTAB_E_CORRUPT;
  };
  if (size < fmt::kCellBoundsFixedSize) return fail("section too small");
  const uint32_t kind = LoadU32(data), robots = LoadU32(data + 4), cells = LoadU32(data + 8);
  if (kind != fmt::kCellBoundsWorldBytes) return fail("unknown bounds kind " + std::to_string(kind));
  if (robots != view->robots.size() || robots != view->model.robots.size()) {
    return fail("robot count differs from META");
  }
  const uint64_t grid_cells = uint64_t{view->grid[0]} * view->grid[1] * view->grid[2];
  if (cells != grid_cells) return fail("cells per robot differ from the grid");
  if (LoadU32(data + 12) != 0) return fail("reserved bytes not zero");
  for (int a = 0; a < 3; ++a) {
    const double origin = LoadF64(data + 16 + 8 * a), step = LoadF64(data + 40 + 8 * a);
    if (!std::isfinite(origin) || !(std::isfinite(step) && step > 0)) {
      return fail("origin or step not finite and > 0");
    }
    view->cell_bounds_origin[a] = origin;
    view->cell_bounds_step[a] = step;
  }
  // robots <= 64, bodies <= 11, cells <= 2^30: no product overflows.
  uint64_t at = fmt::kCellBoundsFixedSize;
  std::vector<const uint8_t*> starts;
  std::vector<int> bodies;
  for (uint32_t r = 0; r < robots; ++r) {
    const int b = 3 + static_cast<int>(view->model.robots[r].tools.size());
    const uint64_t bytes = grid_cells * b * fmt::kCellBoundsBoxSize;
    if (size - at < bytes) return fail("robot " + std::to_string(r) + ": truncated");
    starts.push_back(data + at);
    bodies.push_back(b);
    at += bytes;
  }
  if (at != size) return fail("bytes after the last robot");
  view->cell_bounds = std::move(starts);
  view->cell_bound_bodies = std::move(bodies);
  return 0;
}

}  // namespace ctab::rt
