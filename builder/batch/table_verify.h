// Runs `ctab-build verify` on one table as a child process and reads its
// figures, so that the batch measures exactly what the command measures
// (one implementation of the verify, in builder/tools/cmd_verify.cc).
//
// Invariant: a result is returned only when the command printed its
// complete report (uniform, boundary, motions and result lines); anything
// else is an error carrying the command's stderr.
#ifndef CTAB_BUILDER_BATCH_TABLE_VERIFY_H_
#define CTAB_BUILDER_BATCH_TABLE_VERIFY_H_

#include <cstdint>
#include <string>

#include "builder/batch/catalogue.h"
#include "common/status.h"

namespace ctab {

struct VerifyRequest {
  std::string ctab_build;  // the binary ("/proc/self/exe" from ctab-build itself)
  std::string config;      // the config the table was built from
  std::string table;
  // N uniform queries; boundary and motion counts follow verify's defaults'
  // proportions (N / 10 boundary queries, N / 100 motions).
  uint64_t samples = 100000;
};

// kCancelled when the child died of SIGINT/SIGTERM (Ctrl-C reaches it too).
Result<VerifyFigures> VerifyTable(const VerifyRequest& request);

// Reads the report `ctab-build verify` prints (stdout); exposed for tests.
Result<VerifyFigures> ParseVerifyReport(const std::string& report);

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_TABLE_VERIFY_H_
