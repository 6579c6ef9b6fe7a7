#include "tests/dds/test_tables.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>

#include "common/format/table_writer.h"
#include "common/morton.h"
#include "common/format/table_content.h"

namespace ctab::dds::testing {

std::string MakeTable(const TestTableSpec& spec) {
  TableContent c;
  c.cell = spec.cell;
  for (const std::string& name : spec.robots) {
    RobotInfo r;
    r.name = name;
    r.workspace_min = kWsMin;
    r.workspace_max = kWsMax;
    r.workspace_max[0] += spec.grow_x;
    c.robots.push_back(r);
  }
  c.config_hash = spec.config_hash;
  const uint32_t n = spec.grid_cells;
  c.grid = {n, n, n};
  c.builder_version = "dds test tables";
  int bits = Log2Exact(n);
  MortonSpace space(6, {bits, bits, bits, bits, bits, bits});
  for (uint32_t a = 0; a < c.robots.size(); ++a) {
    for (uint32_t b = a + 1; b < c.robots.size(); ++b) {
      PairTable p;
      p.robot_a = a;
      p.robot_b = b;
      p.layout = Layout::k6D;
      p.axis_cells = {n, n, n, n, n, n};
      // Colliding cells: robot a at the +x edge and robot b at the -x edge
      // (the shared zone between two robots side by side), at the same y,
      // any z, shifted by the variant so versions differ.
      std::vector<uint64_t> codes;
      for (uint64_t k = 0; k < spec.fill_codes; ++k) codes.push_back(2 * k);
      for (uint32_t y = 0; spec.fill_codes == 0 && y < n; ++y) {
        for (uint32_t z = 0; z < n; ++z) {
          uint32_t zb = (z + static_cast<uint32_t>(spec.variant)) % n;
          uint32_t idx[6] = {n - 1, y, z, 0, y, zb};
          codes.push_back(space.Encode(idx));
        }
      }
      std::sort(codes.begin(), codes.end());
      codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
      p.codes = codes;
      p.levels.assign(codes.size(), 0);
      p.colliding_cells = codes.size();
      c.pairs.push_back(p);
    }
  }
  auto bytes = SerializeTable(c);
  if (!bytes.ok()) {
    ADD_FAILURE() << "SerializeTable: " << bytes.status().ToString();
    return "";
  }
  return *bytes;
}

std::vector<double> CellCentre(const TestTableSpec& spec, const std::vector<uint32_t>& cells) {
  std::vector<double> tcp(cells.size());
  for (size_t i = 0; i < cells.size(); ++i) {
    int axis = static_cast<int>(i % 3);
    double size = (kWsMax[axis] - kWsMin[axis]) / spec.grid_cells;
    tcp[i] = kWsMin[axis] + (cells[i] + 0.5) * size;
  }
  return tcp;
}

std::vector<double> RandomTcp(int robots, uint64_t* state) {
  std::vector<double> tcp(3 * robots);
  for (int i = 0; i < 3 * robots; ++i) {
    // splitmix64
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    double u = static_cast<double>(z >> 11) / 9007199254740992.0;
    int axis = i % 3;
    tcp[i] = kWsMin[axis] + u * (kWsMax[axis] - kWsMin[axis]);
  }
  return tcp;
}

void UseProcessTag() {
  std::string tag = "ctabtest-" + std::to_string(::getpid());
  ::setenv("CTAB_DDS_TAG", tag.c_str(), 1);
}

std::string LoopbackConfig() { return std::string(CTAB_SOURCE_DIR) + "/configs/dds-loopback.xml"; }

}  // namespace ctab::dds::testing
