// What a table signature signs: a statement that binds one table file to
// one cell, one version number and one cell model, so that neither an old
// table replayed under a new number, nor a table moved to another cell or
// presented as another model, verifies.
//
// Statement bytes (all integers little-endian):
//   "ctab signed table version v1\0"  domain separation (29 bytes)
//   u8 n, n bytes                     the cell name (1..63 of [A-Za-z0-9_.-])
//   u64                               the version number
//   u64                               the config hash the table stores (its model)
//   u8 1, 32 bytes                    BLAKE2b-256 of the whole table file
//   8 bytes                           the signer's key id
//   u8                                flags: bit 0 = model change
//
// The digest is BLAKE2b-256 (libsodium crypto_generichash) of every byte
// of the file: the XXH64-hashed content and also the section directory,
// build info and footer (outside the XXH64 content hash; the directory says
// where each section lies). XXH64 detects damage, not intent; it is never
// signed.
#ifndef CTAB_COMMON_TRUST_STATEMENT_H_
#define CTAB_COMMON_TRUST_STATEMENT_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/trust/keys.h"

namespace ctab::trust {

inline constexpr size_t kDigestBytes = 32;
using Digest = std::array<uint8_t, kDigestBytes>;
inline constexpr size_t kMaxCellChars = 63;  // schemas/ctab_dds.idl kMaxCellName

// BLAKE2b-256 of the bytes.
Digest TableDigest(const void* bytes, size_t size);

// Cell names as the DDS topics and tables use them: 1..63 of [A-Za-z0-9_.-].
bool IsValidCellName(const std::string& cell);

struct Statement {
  std::string cell;
  uint64_t version = 0;
  uint64_t config_hash = 0;
  Digest digest{};
  KeyId key_id{};
  bool model_change = false;
};

// REQUIRES: IsValidCellName(s.cell).
std::string StatementBytes(const Statement& s);

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_STATEMENT_H_
