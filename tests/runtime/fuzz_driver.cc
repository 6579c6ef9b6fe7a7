// Runs LLVMFuzzerTestOneInput over a corpus without libFuzzer: every golden
// file, then deterministic mutations of each (byte flips, random bytes,
// 32-bit field overwrites, truncations), some resealed so they get past
// the checksums into the structural checks. Exit 0 if nothing crashed.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/runtime/golden_tables.h"
#include "tests/runtime/synthetic_table.h"
#include "tests/runtime/table_bytes.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  const int per_file = argc > 1 ? std::atoi(argv[1]) : 5000;
  ctab::testing::SplitMix rng(2024);
  long runs = 0;
  for (const std::string& name : ctab::testing::GoldenTableNames()) {
    std::ifstream in(ctab::testing::GoldenTablePath(name), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string good = ss.str();
    if (good.empty()) {
      std::fprintf(stderr, "missing golden file %s\n", name.c_str());
      return 1;
    }
    auto run = [&](const std::string& b) {
      LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(b.data()), b.size());
      ++runs;
    };
    run(good);
    for (int i = 0; i < per_file; ++i) {
      std::string b = good;
      const int edits = 1 + rng.Below(8);
      for (int e = 0; e < edits; ++e) {
        const size_t at = rng.Below(static_cast<uint32_t>(b.size()));
        switch (rng.Below(4)) {
          case 0: b[at] ^= static_cast<char>(1 << rng.Below(8)); break;
          case 1: b[at] = static_cast<char>(rng.Below(256)); break;
          case 2: ctab::StoreU32At(&b, at & ~size_t{3}, static_cast<uint32_t>(rng.Next())); break;
          default: b.resize(rng.Below(static_cast<uint32_t>(b.size()) + 1)); break;
        }
        if (b.size() < 4) break;
      }
      if (rng.Below(2) == 0) ctab::testing::Reseal(&b);
      run(b);
    }
  }
  std::printf("fuzz driver: %ld inputs, no crash\n", runs);
  return 0;
}
