#include "common/trust/keys.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/trust/field_lines.h"
#include "common/trust/hex.h"
#include "common/trust/sodium_init.h"

namespace ctab::trust {

namespace {

constexpr std::string_view kSecretHeader = "ctab-ed25519-secret-key v1";
constexpr std::string_view kPublicHeader = "ctab-ed25519-public-key v1";
constexpr char kKeyIdDomain[] = "ctab key id v1";  // hashed with its '\0'

static_assert(kPublicKeyBytes == crypto_sign_PUBLICKEYBYTES);
static_assert(kSecretKeyBytes == crypto_sign_SECRETKEYBYTES);
static_assert(kSeedBytes == crypto_sign_SEEDBYTES);
static_assert(kSignatureBytes == crypto_sign_BYTES);

Status CheckComment(const std::string& comment, const std::string& what) {
  if (!IsPrintableText(comment, kMaxCommentChars)) {
    return Status::InvalidArgument(what + ": the comment must be printable ASCII, at most " +
                                   std::to_string(kMaxCommentChars) + " characters");
  }
  return Status::Ok();
}

Status CheckKeyId(const std::string& hex, const KeyId& expected, const std::string& what) {
  KeyId id{};
  if (!FromHex(hex, id.data(), id.size())) {
    return Status::Corrupt(what + ": key-id is not 16 lower-case hex digits");
  }
  if (id != expected) {
    return Status::Corrupt(what + ": key-id " + hex + " is not the id of the key in the file (" +
                           KeyIdHex(expected) + ")");
  }
  return Status::Ok();
}

Status WriteNew(const std::string& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) return Status::IoError(path + ": " + std::strerror(errno));
  // The mode given to open is masked by the umask: set it exactly.
  Status s = ::fchmod(fd, mode) == 0 ? Status::Ok()
                                     : Status::IoError(path + ": chmod: " + std::strerror(errno));
  const char* p = text.data();
  size_t left = text.size();
  while (s.ok() && left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      s = Status::IoError(path + ": write: " + std::strerror(errno));
      break;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (s.ok() && ::fsync(fd) != 0) s = Status::IoError(path + ": fsync: " + std::strerror(errno));
  if (::close(fd) != 0 && s.ok()) s = Status::IoError(path + ": close: " + std::strerror(errno));
  if (!s.ok()) ::unlink(path.c_str());
  return s;
}

}  // namespace

std::string KeyIdHex(const KeyId& id) { return ToHex(id.data(), id.size()); }

KeyId KeyIdOf(const std::array<uint8_t, kPublicKeyBytes>& public_key) {
  (void)EnsureSodium();
  uint8_t msg[sizeof kKeyIdDomain + kPublicKeyBytes];
  std::memcpy(msg, kKeyIdDomain, sizeof kKeyIdDomain);
  std::memcpy(msg + sizeof kKeyIdDomain, public_key.data(), kPublicKeyBytes);
  uint8_t h[32];
  crypto_generichash(h, sizeof h, msg, sizeof msg, nullptr, 0);
  KeyId id;
  std::memcpy(id.data(), h, id.size());
  return id;
}

SecretKey::~SecretKey() { sodium_memzero(sk.data(), sk.size()); }

Result<SecretKey> GenerateKey(const std::string& comment) {
  CTAB_RETURN_IF_ERROR(EnsureSodium());
  CTAB_RETURN_IF_ERROR(CheckComment(comment, "keygen"));
  SecretKey k;
  crypto_sign_keypair(k.pub.key.data(), k.sk.data());
  k.pub.id = KeyIdOf(k.pub.key);
  k.pub.comment = comment;
  return k;
}

std::string FormatSecretKey(const SecretKey& key) {
  uint8_t seed[kSeedBytes];
  crypto_sign_ed25519_sk_to_seed(seed, key.sk.data());
  std::string out = std::string(kSecretHeader) + "\nkey-id " + KeyIdHex(key.pub.id) + "\nseed " +
                    ToHex(seed, sizeof seed) + "\ncomment " + key.pub.comment + "\n";
  sodium_memzero(seed, sizeof seed);
  return out;
}

std::string FormatPublicKey(const PublicKey& key) {
  return std::string(kPublicHeader) + "\nkey-id " + KeyIdHex(key.id) + "\npublic " +
         ToHex(key.key.data(), key.key.size()) + "\ncomment " + key.comment + "\n";
}

Result<SecretKey> ParseSecretKey(std::string_view text, const std::string& source) {
  CTAB_RETURN_IF_ERROR(EnsureSodium());
  auto f = ParseFieldLines(text, kSecretHeader, {"key-id", "seed", "comment"}, kMaxKeyFileBytes,
                           source);
  if (!f.ok()) return f.status();
  std::vector<std::string>& v = *f;
  uint8_t seed[kSeedBytes];
  if (!FromHex(v[1], seed, sizeof seed)) {
    return Status::Corrupt(source + ": seed is not 64 lower-case hex digits");
  }
  SecretKey k;
  crypto_sign_seed_keypair(k.pub.key.data(), k.sk.data(), seed);
  sodium_memzero(seed, sizeof seed);
  sodium_memzero(v[1].data(), v[1].size());
  k.pub.id = KeyIdOf(k.pub.key);
  CTAB_RETURN_IF_ERROR(CheckKeyId(v[0], k.pub.id, source));
  CTAB_RETURN_IF_ERROR(CheckComment(v[2], source));
  k.pub.comment = v[2];
  k.pub.source = source;
  return k;
}

Result<PublicKey> ParsePublicKey(std::string_view text, const std::string& source) {
  auto f = ParseFieldLines(text, kPublicHeader, {"key-id", "public", "comment"}, kMaxKeyFileBytes,
                           source);
  if (!f.ok()) return f.status();
  const std::vector<std::string>& v = *f;
  PublicKey k;
  if (!FromHex(v[1], k.key.data(), k.key.size())) {
    return Status::Corrupt(source + ": public is not 64 lower-case hex digits");
  }
  k.id = KeyIdOf(k.key);
  CTAB_RETURN_IF_ERROR(CheckKeyId(v[0], k.id, source));
  CTAB_RETURN_IF_ERROR(CheckComment(v[2], source));
  k.comment = v[2];
  k.source = source;
  return k;
}

Status WriteKeyPair(const SecretKey& key, const std::string& out, bool force) {
  const std::string pub = out + ".pub";
  struct stat st;
  for (const std::string& p : {out, pub}) {
    if (::lstat(p.c_str(), &st) == 0) {
      if (!force) return Status::InvalidArgument(p + " exists (--force replaces it)");
      if (::unlink(p.c_str()) != 0) return Status::IoError(p + ": " + std::strerror(errno));
    }
  }
  std::string secret = FormatSecretKey(key);
  Status s = WriteNew(out, secret, 0600);
  sodium_memzero(secret.data(), secret.size());
  if (!s.ok()) return s;
  return WriteNew(pub, FormatPublicKey(key.pub), 0644);
}

Result<SecretKey> ReadSecretKey(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return Status::IoError(path + ": " + std::strerror(errno));
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return Status::InvalidArgument(path + ": mode " + mode +
                                   ": a private key must not be readable by group or others "
                                   "(chmod 600)");
  }
  auto text = ReadBoundedFile(path, kMaxKeyFileBytes);
  if (!text.ok()) return text.status();
  auto k = ParseSecretKey(*text, path);
  sodium_memzero(text->data(), text->size());
  return k;
}

Result<PublicKey> ReadPublicKey(const std::string& path) {
  auto text = ReadBoundedFile(path, kMaxKeyFileBytes);
  if (!text.ok()) return text.status();
  return ParsePublicKey(*text, path);
}

}  // namespace ctab::trust
