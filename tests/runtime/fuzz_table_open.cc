// Fuzz target for the table parser: any bytes must be either refused with a
// negative code or opened into a table that answers queries and motions
// without crashing. libFuzzer entry point; fuzz_driver.cc runs it over the
// golden files and mutations of them when libFuzzer is not available.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "ctab/ctab.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ctab_table* t = nullptr;
  const int rc = ctab_open_memory(data, size, &t);
  if (rc != 0) {
    if (rc > 0 || t != nullptr) std::abort();  // the contract: negative code, no table
    return 0;
  }
  const int robots = ctab_robot_count(t);
  double tcp[3 * 64], to[3 * 64];
  for (int r = 0; r < robots; ++r) {
    double lo[3], hi[3];
    ctab_robot_workspace(t, r, lo, hi);
    for (int a = 0; a < 3; ++a) {
      tcp[3 * r + a] = lo[a] + (hi[a] - lo[a]) * 0.37;
      to[3 * r + a] = lo[a] + (hi[a] - lo[a]) * 0.81;
    }
  }
  uint64_t mask;
  const int q = ctab_query(t, tcp, &mask);
  if (q != CTAB_FREE && q != CTAB_COLLISION) std::abort();
  const int m = ctab_query_motion(t, tcp, to, &mask);
  if (m != CTAB_FREE && m != CTAB_COLLISION) std::abort();
  ctab_close(t);
  return 0;
}
