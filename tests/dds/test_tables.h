// Small, valid tables for the DDS tests, made with SerializeTable from a
// TableContent built here (6D layout, a 4x4x4 grid per robot, a handful of
// colliding cells), so the tests do not depend on the sampler.
#ifndef CTAB_TESTS_DDS_TEST_TABLES_H_
#define CTAB_TESTS_DDS_TEST_TABLES_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ctab::dds::testing {

struct TestTableSpec {
  std::string cell = "test_cell";
  std::vector<std::string> robots = {"left", "right"};
  // Which 6D cells (robot a x,y,z, robot b x,y,z indices, 0..3) collide.
  // Different variants give different content hashes and answers.
  int variant = 0;
  uint32_t grid_cells = 4;  // power of two, 2..1024
  // > 0: instead of the pattern above, this many level-0 codes (every
  // second code from 0, never a complete sibling set) for blobs of a chosen
  // size, ~9 bytes per code (benchmarks of large versions).
  uint64_t fill_codes = 0;
  uint64_t config_hash = 0;
  // Added to every robot's workspace max x: another model, same cells.
  double grow_x = 0.0;
};

// The table file bytes. Aborts the test (gtest ADD_FAILURE + empty) on error.
std::string MakeTable(const TestTableSpec& spec);

// TCP (3 doubles per robot) at the centre of the given cells: robot r at
// cell (i[3r], i[3r+1], i[3r+2]).
std::vector<double> CellCentre(const TestTableSpec& spec, const std::vector<uint32_t>& cells);

// Random TCPs inside the workspaces (uniform), seeded.
std::vector<double> RandomTcp(int robots, uint64_t* state);

// The workspace every test robot has (base frame), metres.
inline constexpr std::array<double, 3> kWsMin = {-0.4, -0.4, -0.8};
inline constexpr std::array<double, 3> kWsMax = {0.4, 0.4, -0.55};

// A unique discovery tag for this process, set in CTAB_DDS_TAG (read by
// configs/dds-loopback.xml) so concurrent test runs never match each other.
void UseProcessTag();
// Absolute path of configs/dds-loopback.xml.
std::string LoopbackConfig();

}  // namespace ctab::dds::testing

#endif  // CTAB_TESTS_DDS_TEST_TABLES_H_
