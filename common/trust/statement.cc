#include "common/trust/statement.h"

#include <sodium.h>

#include "common/trust/sodium_init.h"

namespace ctab::trust {

namespace {

constexpr char kDomain[] = "ctab signed table version v1";  // with its '\0'
constexpr uint8_t kDigestBlake2b256 = 1;
constexpr uint8_t kFlagModelChange = 1;

void PutU64(std::string* out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>(v >> (8 * i)));
}

}  // namespace

Digest TableDigest(const void* bytes, size_t size) {
  (void)EnsureSodium();
  Digest d{};
  crypto_generichash(d.data(), d.size(), static_cast<const unsigned char*>(bytes), size, nullptr,
                     0);
  return d;
}

bool IsValidCellName(const std::string& cell) {
  if (cell.empty() || cell.size() > kMaxCellChars) return false;
  for (char c : cell) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string StatementBytes(const Statement& s) {
  std::string out(kDomain, sizeof kDomain);
  out.push_back(static_cast<char>(s.cell.size()));
  out += s.cell;
  PutU64(&out, s.version);
  PutU64(&out, s.config_hash);
  out.push_back(static_cast<char>(kDigestBlake2b256));
  out.append(reinterpret_cast<const char*>(s.digest.data()), s.digest.size());
  out.append(reinterpret_cast<const char*>(s.key_id.data()), s.key_id.size());
  out.push_back(static_cast<char>(s.model_change ? kFlagModelChange : 0));
  return out;
}

}  // namespace ctab::trust
