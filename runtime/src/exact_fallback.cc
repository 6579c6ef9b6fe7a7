#include "runtime/src/exact_fallback.h"

#include <new>
#include <utility>
#include <vector>

#include "common/model/exact_check.h"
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
  // Unreachable (-1) counts as colliding, see the header.
  return impl_->checker.PairState(k, tcp) != 0;
}

}  // namespace ctab::rt
