// What `ctab-build sign` and `ctab-build publish --sign` share: a table's
// signature made from its own bytes (the config hash and cell name come
// from the opened table, never from the command line alone).
#ifndef CTAB_BUILDER_TOOLS_TABLE_SIGNING_H_
#define CTAB_BUILDER_TOOLS_TABLE_SIGNING_H_

#include <cstdint>
#include <string>

#include "common/status.h"
#include "common/trust/signature_file.h"

namespace ctab {

// Opens bytes (fully verified), refuses a table of another cell than
// `cell`, reads the private key at key_path and signs. The result is the
// signature file's text.
Result<std::string> SignTableBytes(const std::string& bytes, const std::string& cell,
                                   uint64_t version, bool model_change,
                                   const std::string& key_path);

// Writes text to path (replacing it) with WriteFileAtomically
// (common/atomic_file.h): durable, never a partial signature.
Status WriteSignatureFile(const std::string& path, const std::string& text);

}  // namespace ctab

#endif  // CTAB_BUILDER_TOOLS_TABLE_SIGNING_H_
