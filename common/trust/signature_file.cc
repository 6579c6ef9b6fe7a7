#include "common/trust/signature_file.h"

#include <cstdio>

#include "common/trust/field_lines.h"
#include "common/trust/hex.h"

namespace ctab::trust {

namespace {

constexpr std::string_view kHeader = "ctab-table-signature v1";
constexpr std::string_view kDigestPrefix = "blake2b-256:";

std::string Hex64(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// Decimal without sign, spaces or leading zeros; false on overflow.
bool ParseDecimal(const std::string& s, uint64_t* out) {
  if (s.empty() || s.size() > 20 || (s.size() > 1 && s[0] == '0')) return false;
  uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    const uint64_t d = static_cast<uint64_t>(c - '0');
    if (v > (UINT64_MAX - d) / 10) return false;
    v = v * 10 + d;
  }
  *out = v;
  return true;
}

bool ParseHex64(const std::string& s, uint64_t* out) {
  uint8_t b[8];
  if (!FromHex(s, b, sizeof b)) return false;
  uint64_t v = 0;
  for (uint8_t x : b) v = v << 8 | x;
  *out = v;
  return true;
}

}  // namespace

std::string FormatSignature(const TableSignature& s) {
  const Statement& st = s.statement;
  return std::string(kHeader) + "\nkey-id " + KeyIdHex(st.key_id) + "\ncell " + st.cell +
         "\nversion " + std::to_string(st.version) + "\nconfig-hash " + Hex64(st.config_hash) +
         "\ndigest " + std::string(kDigestPrefix) + ToHex(st.digest.data(), st.digest.size()) +
         "\nmodel-change " + (st.model_change ? "yes" : "no") + "\nsignature " +
         ToHex(s.signature.data(), s.signature.size()) + "\n";
}

Result<TableSignature> ParseSignature(std::string_view text, const std::string& what) {
  auto f = ParseFieldLines(text, kHeader,
                           {"key-id", "cell", "version", "config-hash", "digest", "model-change",
                            "signature"},
                           kMaxSignatureFileBytes, what);
  if (!f.ok()) return f.status();
  const std::vector<std::string>& v = *f;
  TableSignature s;
  Statement& st = s.statement;
  auto bad = [&](const char* field, const char* expected) {
    return Status::Corrupt(what + ": " + field + " is not " + expected);
  };
  if (!FromHex(v[0], st.key_id.data(), st.key_id.size())) {
    return bad("key-id", "16 lower-case hex digits");
  }
  if (!IsValidCellName(v[1])) return bad("cell", "1..63 of [A-Za-z0-9_.-]");
  st.cell = v[1];
  if (!ParseDecimal(v[2], &st.version)) return bad("version", "a decimal number");
  if (!ParseHex64(v[3], &st.config_hash)) return bad("config-hash", "16 lower-case hex digits");
  const std::string& d = v[4];
  if (d.compare(0, kDigestPrefix.size(), kDigestPrefix) != 0 ||
      !FromHex(std::string_view(d).substr(kDigestPrefix.size()), st.digest.data(),
               st.digest.size())) {
    return bad("digest", "blake2b-256: and 64 lower-case hex digits");
  }
  if (v[5] == "yes") {
    st.model_change = true;
  } else if (v[5] != "no") {
    return bad("model-change", "yes or no");
  }
  if (!FromHex(v[6], s.signature.data(), s.signature.size())) {
    return bad("signature", "128 lower-case hex digits");
  }
  return s;
}

std::string DefaultSignaturePath(const std::string& table_path) { return table_path + ".sig"; }

}  // namespace ctab::trust
