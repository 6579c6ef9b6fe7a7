// Ed25519 signing keys (libsodium crypto_sign) and their files.
//
//   NAME      the private key, mode 0600:
//               ctab-ed25519-secret-key v1
//               key-id <16 hex digits>
//               seed <64 hex digits>
//               comment <text>
//   NAME.pub  the public key:
//               ctab-ed25519-public-key v1
//               key-id <16 hex digits>
//               public <64 hex digits>
//               comment <text>
//
// The key id is the first 8 bytes of BLAKE2b-256("ctab key id v1\0" ||
// public key): it names the key in signatures, logs and trust sets. Files
// are parsed strictly (field_lines.h); a key id that is not the one of the
// key in the file is refused.
#ifndef CTAB_COMMON_TRUST_KEYS_H_
#define CTAB_COMMON_TRUST_KEYS_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/status.h"

namespace ctab::trust {

inline constexpr size_t kPublicKeyBytes = 32;
inline constexpr size_t kSeedBytes = 32;
inline constexpr size_t kSecretKeyBytes = 64;  // libsodium's: seed || public key
inline constexpr size_t kSignatureBytes = 64;
inline constexpr size_t kKeyIdBytes = 8;
inline constexpr size_t kMaxKeyFileBytes = 1024;
inline constexpr size_t kMaxCommentChars = 200;

using KeyId = std::array<uint8_t, kKeyIdBytes>;

std::string KeyIdHex(const KeyId& id);
KeyId KeyIdOf(const std::array<uint8_t, kPublicKeyBytes>& public_key);

struct PublicKey {
  std::array<uint8_t, kPublicKeyBytes> key{};
  KeyId id{};
  std::string comment;
  std::string source;  // the file it came from ("" if made here)
};

// A private key; its bytes are wiped when it is destroyed.
struct SecretKey {
  std::array<uint8_t, kSecretKeyBytes> sk{};
  PublicKey pub;

  SecretKey() = default;
  SecretKey(const SecretKey&) = default;
  SecretKey& operator=(const SecretKey&) = default;
  ~SecretKey();
};

// A new random key pair (comment: printable ASCII, up to kMaxCommentChars).
Result<SecretKey> GenerateKey(const std::string& comment);

std::string FormatSecretKey(const SecretKey& key);
std::string FormatPublicKey(const PublicKey& key);
Result<SecretKey> ParseSecretKey(std::string_view text, const std::string& source);
Result<PublicKey> ParsePublicKey(std::string_view text, const std::string& source);

// Writes out (mode 0600) and out + ".pub" (mode 0644). Refuses if either
// exists unless force (then both are replaced; an old private key file is
// removed first, so its mode is not inherited).
Status WriteKeyPair(const SecretKey& key, const std::string& out, bool force);

// Reads a private key; refuses one that group or others may read.
Result<SecretKey> ReadSecretKey(const std::string& path);
Result<PublicKey> ReadPublicKey(const std::string& path);

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_KEYS_H_
