// Fuzz target that reseals before it opens: the input's checksums, content
// hash, directory and footer checksums are recomputed (table_bytes.h
// Reseal), so every mutation the fuzzer makes reaches the reader's
// structural and semantic checks. A table the reader accepts must then
// survive every query path, and every path must agree with the reference
// (every_query_path.h); anything else aborts. libFuzzer entry point;
// ctab_runtime_fuzz_reseal_driver runs it over the golden files and
// mutations of them when libFuzzer is not available.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "runtime/src/pair_bitmap.h"
#include "runtime/src/table.h"
#include "tests/runtime/every_query_path.h"
#include "tests/runtime/table_bytes.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string b(reinterpret_cast<const char*>(data), size);
  ctab::testing::Reseal(&b);
  // Both bitmap budgets: bitmaps and kernels, and every pair on its directory.
  for (uint64_t budget : {ctab::rt::kBitmapBudgetBytes, uint64_t{0}}) {
    std::unique_ptr<ctab::rt::Table> t;
    std::string detail;
    const int rc =
        ctab::rt::Table::OpenMemoryWithBitmapBudget(b.data(), b.size(), budget, &t, &detail);
    if (rc != 0) {
      if (rc > 0 || t != nullptr || detail.empty()) std::abort();  // the contract
      return 0;
    }
    const std::string problem = ctab::testing::CheckEveryQueryPath(t.get(), size, 16, 8);
    if (!problem.empty()) {
      std::fprintf(stderr, "fuzz_table_reseal: %s\n", problem.c_str());
      std::abort();
    }
  }
  return 0;
}
