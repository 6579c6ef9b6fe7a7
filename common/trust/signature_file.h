// A detached table signature: the statement's fields (statement.h) and the
// Ed25519 signature over its bytes, as a small text file (TABLE.sig beside
// a table at rest, the same bytes in a DDS TableVersion's signature):
//
//   ctab-table-signature v1
//   key-id <16 hex digits>
//   cell <name>
//   version <decimal>
//   config-hash <16 hex digits>
//   digest blake2b-256:<64 hex digits>
//   model-change yes|no
//   signature <128 hex digits>
//
// At most kMaxSignatureFileBytes; parsed strictly (field_lines.h: one
// spelling per value, lower-case hex, no leading zeros, nothing extra).
// The fields say what the signer claims; a verifier rebuilds the statement
// from what it actually holds (sign_verify.h) and never trusts them.
#ifndef CTAB_COMMON_TRUST_SIGNATURE_FILE_H_
#define CTAB_COMMON_TRUST_SIGNATURE_FILE_H_

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "common/status.h"
#include "common/trust/keys.h"
#include "common/trust/statement.h"

namespace ctab::trust {

// Also the bound of the DDS field (schemas/ctab_dds.idl kMaxSignatureBytes).
inline constexpr size_t kMaxSignatureFileBytes = 1024;

struct TableSignature {
  Statement statement;
  std::array<uint8_t, kSignatureBytes> signature{};
};

std::string FormatSignature(const TableSignature& s);
Result<TableSignature> ParseSignature(std::string_view text, const std::string& what);
// TABLE.sig, the default place of a table file's signature.
std::string DefaultSignaturePath(const std::string& table_path);

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_SIGNATURE_FILE_H_
