#include "runtime/src/exact_fallback.h"

#include <new>
#include <utility>
#include <vector>

#include "common/model/exact_check.h"
#include "common/model/sat.h"
#include "common/model/table_model.h"

namespace ctab::rt {

struct ExactFallback::Impl {
  explicit Impl(const TableView& view, std::vector<RobotPair> pairs)
      : checker(ConfigOfModel(view.cell, Infos(view), view.grid, view.model), std::move(pairs)) {}
  static std::vector<RobotInfo> Infos(const TableView& view) {
    std::vector<RobotInfo> out;
    for (const RobotView& r : view.robots) out.push_back({r.name, r.workspace_min, r.workspace_max});
    return out;
  }
  ExactChecker checker;
};

ExactFallback::ExactFallback(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ExactFallback::~ExactFallback() = default;

std::unique_ptr<ExactFallback> ExactFallback::Create(const TableView& view) {
  try {
    std::vector<RobotPair> pairs;
    for (const PairView& p : view.pairs) {
      pairs.push_back({static_cast<int>(p.robot_a), static_cast<int>(p.robot_b)});
    }
    return std::unique_ptr<ExactFallback>(
        new ExactFallback(std::make_unique<Impl>(view, std::move(pairs))));
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

const ExactChecker& ExactFallback::checker() const { return impl_->checker; }

bool ExactFallback::PairCollides(int k, const double* tcp) const noexcept {
  const ExactChecker& c = impl_->checker;
  const RobotPair& pair = c.pairs()[k];
  // The bodies and the box test of ExactChecker (the same functions, in the
  // same order), so the answer is the exact check's for this pair.
  BodySet a, b;
  if (!c.robots()[pair.a].Bodies(
          Eigen::Vector3d(tcp[3 * pair.a], tcp[3 * pair.a + 1], tcp[3 * pair.a + 2]), &a) ||
      !c.robots()[pair.b].Bodies(
          Eigen::Vector3d(tcp[3 * pair.b], tcp[3 * pair.b + 1], tcp[3 * pair.b + 2]), &b)) {
    return true;
  }
  for (int i = 0; i < a.count; ++i) {
    for (int j = 0; j < b.count; ++j) {
      if (ObbOverlap(a.body[i], b.body[j])) return true;
    }
  }
  return false;
}

}  // namespace ctab::rt
