// The prepared robot cells of a build, and the file that hands them to
// worker processes.
//
// Stage 1 of a build (RobotCells, robot_cells.h) costs a fifth of a
// single-thread two_delta_fine build and does not depend on the shard, so
// `ctab-build build --processes P` computes it once in the parent, writes it
// to its work directory and every `ctab-build shard --robot-cells FILE`
// worker reads it instead of recomputing it; MPI ranks get the same bytes by
// broadcast (mpi_build.h). The doubles are copied bit for bit, so a shard
// computed from the file has exactly the bytes of one computed from scratch.
//
// Byte layout (integers and doubles little-endian; f64 = IEEE bits):
//
//   offset  field
//   0       magic "CTABRCEL"                                  8 bytes
//   8       u32 format version (kRobotCellsFormatVersion)
//   12      u32 flags (0; reserved)
//   16      u64 config hash (ConfigHash of the config computed for)
//   24      u32 grid[3]
//   36      u32 swept subdivisions (SweptOptions)
//   40      u32 robot count R (all robots of the config)
//   44      u32 builder version length L, then L bytes
//   44+4+L  per robot: u32 present (0: no pair needs it, 1), u32 body count B
//           then per present robot, cells = grid[0] * grid[1] * grid[2]:
//             cells * B bodies (Obb: center[3], axes[9] column-major, half[3])
//             cells * B body AABBs (lo[3], hi[3])
//             cells cell AABBs (lo[3], hi[3])
//   end-8   u64 XXH64 (seed 0) of every byte before it
//
// Size: 8 * (cells * (21 B + 6)) bytes per robot, 24 MB per robot of
// two_delta_fine (32^3, B = 4), 190 MB at 64^3.
//
// Thread safety: PreparedRobotCells is immutable once built; functions are
// reentrant.
#ifndef CTAB_BUILDER_SAMPLE_ROBOT_CELLS_FILE_H_
#define CTAB_BUILDER_SAMPLE_ROBOT_CELLS_FILE_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "builder/sample/robot_cells.h"
#include "builder/config/cell_config.h"
#include "builder/swept/swept_bodies.h"
#include "common/status.h"

namespace ctab {

inline constexpr char kRobotCellsMagic[8] = {'C', 'T', 'A', 'B', 'R', 'C', 'E', 'L'};
inline constexpr uint32_t kRobotCellsFormatVersion = 1;

// The robot cells of every robot some pair of a build needs.
struct PreparedRobotCells {
  uint64_t config_hash = 0;
  std::array<uint32_t, 3> grid{};
  SweptOptions swept;
  std::string builder_version;
  // One entry per robot of the config, in config order; null for a robot
  // that no pair of the build needs (PlanPairs).
  std::vector<std::shared_ptr<const RobotCells>> robots;
};

// The builder version the cells are computed by (recorded in the file: a
// file of another builder is refused).
const std::string& RobotCellsBuilderVersion();

// Computes the robot cells of every robot a pair of `config` needs, robots
// equal in their base frames sharing the work (RobotCells::ComputeAll), with
// `threads` OpenMP threads (0 = all cores). REQUIRES: config validated.
PreparedRobotCells PrepareRobotCells(const CellConfig& config, const SweptOptions& swept,
                                     int threads);

// Checks that `cells` were prepared for this build: same config hash, grid,
// swept options, builder version and robot count, and every robot in
// `needed` (config robot indices) present with `body_counts[r]` bodies.
// kMismatch naming `name` and what differs otherwise.
Status CheckRobotCellsFor(const PreparedRobotCells& cells, const CellConfig& config,
                          const SweptOptions& swept, const std::vector<int>& needed,
                          const std::vector<int>& body_counts, const std::string& name);

// The file bytes of `cells`.
std::string SerializeRobotCells(const PreparedRobotCells& cells);

// Writes the file bytes of `cells` to `path`, through a temporary file in
// the same directory (mapped and filled in place: no copy of the bytes in
// memory) and rename, without fsync: the file hands the cells to the
// workers of one build, which read it from the page cache (a file torn by
// a machine crash is refused by its checksum). kIoError on failure.
Status WriteRobotCellsFile(const PreparedRobotCells& cells, const std::string& path);

// Parses and validates (size, magic, version, checksum, counts) `size`
// bytes at `data`. Errors (kCorrupt: truncated, bad magic, checksum;
// kUnsupported: another format version) name `name`.
Result<PreparedRobotCells> ParseRobotCells(const char* data, size_t size, const std::string& name);

// Maps the file at `path` read-only and parses it (ParseRobotCells); the
// mapping is gone when this returns. kNotFound / kIoError for the file.
Result<PreparedRobotCells> ReadRobotCellsFile(const std::string& path);

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_ROBOT_CELLS_FILE_H_
