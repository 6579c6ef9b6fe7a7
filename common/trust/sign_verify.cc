#include "common/trust/sign_verify.h"

#include <sodium.h>

#include <cstdio>

#include "common/trust/sodium_init.h"

namespace ctab::trust {

namespace {

std::string Hex64(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

SignatureCheck Invalid(SignatureCheck c, std::string reason) {
  c.state = SignatureState::kInvalid;
  c.reason = std::move(reason);
  return c;
}

}  // namespace

const char* SignatureStateName(SignatureState s) {
  switch (s) {
    case SignatureState::kNone: return "none";
    case SignatureState::kValid: return "valid";
    case SignatureState::kInvalid: return "invalid";
  }
  return "invalid";
}

Result<TableSignature> SignTable(const SecretKey& key, const void* bytes, size_t size,
                                 const std::string& cell, uint64_t version, uint64_t config_hash,
                                 bool model_change) {
  CTAB_RETURN_IF_ERROR(EnsureSodium());
  if (!IsValidCellName(cell)) {
    return Status::InvalidArgument("cell '" + cell + "': 1..63 of [A-Za-z0-9_.-]");
  }
  TableSignature s;
  Statement& st = s.statement;
  st.cell = cell;
  st.version = version;
  st.config_hash = config_hash;
  st.digest = TableDigest(bytes, size);
  st.key_id = key.pub.id;
  st.model_change = model_change;
  const std::string msg = StatementBytes(st);
  crypto_sign_detached(s.signature.data(), nullptr, reinterpret_cast<const unsigned char*>(msg.data()),
                       msg.size(), key.sk.data());
  return s;
}

SignatureCheck CheckClaims(const TrustedKeys& trusted, std::string_view text, const Expected& e) {
  SignatureCheck c;
  if (text.empty()) {
    c.reason = "unsigned";
    return c;
  }
  auto parsed = ParseSignature(text, "signature");
  if (!parsed.ok()) return Invalid(std::move(c), parsed.status().message());
  c.parsed = true;
  c.signature = std::move(*parsed);
  const Statement& st = c.signature.statement;
  c.signer = trusted.Find(st.key_id);
  if (c.signer == nullptr) {
    return Invalid(std::move(c), "signed by unknown key " + KeyIdHex(st.key_id));
  }
  if (st.cell != e.cell) {
    return Invalid(std::move(c), "signed for cell '" + st.cell + "', not '" + e.cell + "'");
  }
  if (e.version && st.version != *e.version) {
    return Invalid(std::move(c), "signed for version " + std::to_string(st.version) + ", not " +
                                     std::to_string(*e.version) + " (replayed or renumbered)");
  }
  if (e.config_hash && st.config_hash != *e.config_hash) {
    return Invalid(std::move(c), "signed for config hash " + Hex64(st.config_hash) +
                                     ", the table has " + Hex64(*e.config_hash));
  }
  c.state = SignatureState::kValid;
  return c;
}

SignatureCheck VerifyWithDigest(const TrustedKeys& trusted, std::string_view text,
                                const Digest& digest, const Expected& e) {
  SignatureCheck c = CheckClaims(trusted, text, e);
  if (!c.valid()) return c;
  if (EnsureSodium().ok() == false) return Invalid(std::move(c), "libsodium unavailable");
  // The statement as this verifier holds it; only the key id and the flag
  // come from the file (the key id selects the key; the flag only widens
  // what the signer allowed, and it is signed).
  Statement st = c.signature.statement;
  st.cell = e.cell;
  if (e.version) st.version = *e.version;
  if (e.config_hash) st.config_hash = *e.config_hash;
  if (st.digest != digest) {
    return Invalid(std::move(c), "signed digest is not this table's (another table's signature)");
  }
  st.digest = digest;
  const std::string msg = StatementBytes(st);
  if (crypto_sign_verify_detached(c.signature.signature.data(),
                                  reinterpret_cast<const unsigned char*>(msg.data()), msg.size(),
                                  c.signer->key.data()) != 0) {
    return Invalid(std::move(c), "signature does not verify under key " + KeyIdHex(c.signer->id));
  }
  return c;
}

SignatureCheck VerifyTableSignature(const TrustedKeys& trusted, std::string_view text,
                                    const void* bytes, size_t size, const Expected& e) {
  return VerifyWithDigest(trusted, text, TableDigest(bytes, size), e);
}

}  // namespace ctab::trust
