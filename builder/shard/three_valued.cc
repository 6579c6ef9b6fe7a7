#include "builder/shard/three_valued.h"

#include <memory>
#include <vector>

#include "builder/encode/condense.h"
#include "builder/encode/layout_encode.h"
#include "builder/sample/cell_bounds.h"
#include "builder/sample/colliding_cells.h"
#include "builder/sample/pair_space.h"
#include "common/model/delta_robot.h"
#include "common/model/table_model.h"

namespace ctab {

Status MakeThreeValued(const CellConfig& config, int threads, TableContent* content) {
  if (content->robots.size() != config.robots.size() || content->grid != config.grid) {
    return Status::InvalidArgument("three-valued: the table was not built from this config");
  }
  std::vector<std::unique_ptr<RobotCores>> cores(config.robots.size());
  content->colliding.clear();
  for (size_t k = 0; k < content->pairs.size(); ++k) {
    const PairTable& t = content->pairs[k];
    for (uint32_t r : {t.robot_a, t.robot_b}) {
      if (cores[r] == nullptr) {
        const DeltaRobot robot(config.robots[r]);
        cores[r] = std::make_unique<RobotCores>(RobotCores::Compute(robot, config.grid, threads));
      }
    }
    std::vector<int> split;
    for (int i = 0; i < 6 - LayoutDims(t.layout); ++i) split.push_back(t.split[i]);
    const PairSpace space =
        MakePairSpace(t.robot_a, t.robot_b, t.layout, split, t.folded, config.grid);
    const std::vector<uint64_t> cells =
        CollidingCells(space, t, *cores[t.robot_a], *cores[t.robot_b], threads);
    PairTable colliding;
    // Threshold 0: clustering only adds cells, which the colliding set must
    // never do.
    CTAB_RETURN_IF_ERROR(EncodePairTable(space, NodesFromCells(space, cells), 0, &colliding));
    content->colliding.push_back(std::move(colliding));
  }
  content->model = ModelOfConfig(config);
  content->cell_bounds = ComputeCellBounds(config, threads);
  content->three_valued = true;
  return Status::Ok();
}

}  // namespace ctab
