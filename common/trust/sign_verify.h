// Signing a table file and checking its signature against trusted keys.
//
// A verifier never takes the signed fields on trust: it rebuilds the
// statement (statement.h) from what it holds (the cell it serves, the
// version number the table came with, the table's config hash, the digest
// of the bytes it has) and checks the Ed25519 signature over that. The
// claimed fields only make the reasons precise ("signed for version 5, not
// 9"); editing them in the file cannot make a signature verify.
#ifndef CTAB_COMMON_TRUST_SIGN_VERIFY_H_
#define CTAB_COMMON_TRUST_SIGN_VERIFY_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "common/status.h"
#include "common/trust/keys.h"
#include "common/trust/signature_file.h"
#include "common/trust/statement.h"
#include "common/trust/trusted_keys.h"

namespace ctab::trust {

// Signs bytes (a whole table file) as version `version` of `cell`, for the
// model with config_hash.
Result<TableSignature> SignTable(const SecretKey& key, const void* bytes, size_t size,
                                 const std::string& cell, uint64_t version, uint64_t config_hash,
                                 bool model_change);

// What the verifier holds. An unset version or config hash is taken as
// claimed (a file at rest has no version of its own; a caller that checks
// the config hash after opening the table compares it with the claim).
struct Expected {
  std::string cell;
  std::optional<uint64_t> version;
  std::optional<uint64_t> config_hash;
};

enum class SignatureState { kNone, kValid, kInvalid };
const char* SignatureStateName(SignatureState s);  // "none", "valid", "invalid"

struct SignatureCheck {
  SignatureState state = SignatureState::kNone;
  std::string reason;         // why not valid ("" if valid)
  bool parsed = false;        // signature holds the parsed file
  TableSignature signature;
  const PublicKey* signer = nullptr;  // the trusted key that signed, if known
  bool valid() const { return state == SignatureState::kValid; }
};

// The checks that need neither the table nor the digest: the file parses,
// its key is trusted, it is for this cell and (if set) version. valid()
// here means only "worth verifying in full". Empty text: kNone.
SignatureCheck CheckClaims(const TrustedKeys& trusted, std::string_view text, const Expected& e);

// The full check over the digest of the table's bytes.
SignatureCheck VerifyWithDigest(const TrustedKeys& trusted, std::string_view text,
                                const Digest& digest, const Expected& e);
// TableDigest(bytes) and VerifyWithDigest.
SignatureCheck VerifyTableSignature(const TrustedKeys& trusted, std::string_view text,
                                    const void* bytes, size_t size, const Expected& e);

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_SIGN_VERIFY_H_
