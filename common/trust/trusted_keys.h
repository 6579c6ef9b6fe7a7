// The public keys a server (or ctab info) trusts: one .pub file, or every
// *.pub file in a directory (several keys at once: a key rotation keeps the
// old and the new key trusted until every published version is signed with
// the new one). Every .pub file must parse; a malformed one is an error at
// load, never silently skipped. Other files in the directory are ignored.
#ifndef CTAB_COMMON_TRUST_TRUSTED_KEYS_H_
#define CTAB_COMMON_TRUST_TRUSTED_KEYS_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "common/trust/keys.h"

namespace ctab::trust {

// At most this many keys in a trust directory: a rotation needs two or
// three; a directory with thousands is a mistake.
inline constexpr size_t kMaxTrustedKeys = 64;

class TrustedKeys {
 public:
  static Result<TrustedKeys> Load(const std::string& path);
  // A set made in memory (tests, tools).
  static TrustedKeys Of(std::vector<PublicKey> keys);

  // The key with this id, nullptr if it is not trusted.
  const PublicKey* Find(const KeyId& id) const;
  const std::vector<PublicKey>& keys() const { return keys_; }
  // "2 keys (0123456789abcdef, fedcba9876543210) from DIR", for logs.
  std::string Describe() const;

 private:
  std::vector<PublicKey> keys_;
  std::string source_;
};

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_TRUSTED_KEYS_H_
