// Stage 6b: the shard file, one shard's share of a build, self-describing.
//
// Byte layout (all integers little-endian; "str" = u32 length + bytes):
//
//   offset  field
//   0       magic "CTABSHRD"                                  8 bytes
//   8       u32 format version (kShardFormatVersion)
//   12      u32 flags (0; reserved)
//   16      u64 config hash (ConfigHash of the config built)
//   24      u64 options fingerprint (OptionsFingerprint)
//   32      u32 shard index K, u32 shard count S
//   40      str cell name, str builder version
//           u32 grid[3], u32 layout dims, u32 threshold, u32 symmetry (0 auto,
//           1 off), u32 subdivisions, u32 split count, u32 split[2]
//           u32 robot count, per robot: str name, f64 workspace min[3], max[3]
//           u32 pair count, per pair:
//             u32 robot a, u32 robot b, u32 folded, u32 axis_cells[6]
//             u32 payload words W, u32 payload count P, u64 words[P * W]
//             u64 node count N, u64 codes[N], u8 levels[N], u32 ids[N]
//   end-8   u64 XXH64 (seed 0) of every byte before it
//
// Payloads are stored by value (a shard-local dictionary): global slice ids
// are assigned at merge. Nodes are the shard's blocks' condensed nodes,
// sorted by code.
#ifndef CTAB_BUILDER_SHARD_SHARD_FILE_H_
#define CTAB_BUILDER_SHARD_SHARD_FILE_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/sample/node_list.h"
#include "builder/sample/pair_space.h"
#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

inline constexpr char kShardMagic[8] = {'C', 'T', 'A', 'B', 'S', 'H', 'R', 'D'};
inline constexpr uint32_t kShardFormatVersion = 1;

struct ShardPair {
  PairSpace space;
  NodeList nodes;
};

struct ShardFile {
  uint64_t config_hash = 0;
  uint64_t options_fingerprint = 0;
  uint32_t shard_index = 0;
  uint32_t shard_count = 1;
  std::string cell;
  std::string builder_version;
  std::array<uint32_t, 3> grid{};
  Layout layout = Layout::k4D;
  uint32_t threshold = 0;
  SymmetryMode symmetry = SymmetryMode::kAuto;
  uint32_t subdivisions = 0;
  std::vector<int> split;  // resolved split axes
  std::vector<RobotInfo> robots;
  std::vector<ShardPair> pairs;
};

// A hash of everything besides the config that changes the table: layout,
// resolved split axes, threshold, symmetry mode, swept options, the builder
// version and the shard format version.
uint64_t OptionsFingerprint(Layout layout, const std::vector<int>& split, uint32_t threshold,
                            SymmetryMode symmetry, const SweptOptions& swept,
                            const std::string& builder_version);

std::string SerializeShard(const ShardFile& shard);

// Parses and fully validates `bytes` (checksum, bounds, every field, node
// order and alignment, payload ids). Errors name `name`.
Result<ShardFile> ParseShard(const std::string& bytes, const std::string& name);

}  // namespace ctab

#endif  // CTAB_BUILDER_SHARD_SHARD_FILE_H_
