// ConfigHash: XXH64 of a canonical little-endian serialization of the parsed
// values. Doubles go in by bit pattern (the loader already turned -0 into 0),
// strings with their length, lists with their count, in config order. The
// `table:` options and `source` are left out (see cell_config.h). Any change
// here changes every table's recorded hash: bump kHashFormat when it does.
#include <cstring>
#include <string>
#include <vector>

#include "common/model/cell.h"
#include "common/xxhash64.h"

namespace ctab {
namespace {

constexpr uint64_t kHashFormat = 1;  // version of the serialization below

class Canon {
 public:
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void F64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    U64(bits);
  }
  void Str(const std::string& s) {
    U64(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void Vec3(const std::array<double, 3>& v) {
    for (double d : v) F64(d);
  }
  const std::vector<unsigned char>& bytes() const { return bytes_; }

 private:
  std::vector<unsigned char> bytes_;
};

}  // namespace

uint64_t ConfigHash(const CellConfig& c) {
  Canon k;
  k.Str("ctab-cell-config");
  k.U64(kHashFormat);
  k.Str(c.cell);
  k.U64(c.robots.size());
  for (const RobotConfig& r : c.robots) {
    k.Str(r.name);
    k.Str(r.kind);
    const DeltaGeometry& g = r.geometry;
    for (double d :
         {g.base_radius, g.upper_arm, g.lower_arm, g.plate_radius, g.lower_arm_width, g.rod_radius})
      k.F64(d);
    k.U64(r.tools.size());
    for (const ToolBox& t : r.tools) {
      k.Vec3(t.center);
      k.Vec3(t.half_extents);
    }
    k.Vec3(r.mount.position);
    k.F64(r.mount.yaw);
    k.Vec3(r.workspace.min);
    k.Vec3(r.workspace.max);
  }
  for (uint32_t n : c.grid) k.U64(n);
  k.U64(c.pairs_auto ? 1 : 0);
  k.U64(c.pairs.size());
  for (const auto& [a, b] : c.pairs) {
    k.U64(static_cast<uint64_t>(a));
    k.U64(static_cast<uint64_t>(b));
  }
  return Xxh64(k.bytes().data(), k.bytes().size());
}

}  // namespace ctab
