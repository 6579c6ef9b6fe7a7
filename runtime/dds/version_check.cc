#include "runtime/dds/version_check.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "common/trust/sign_verify.h"
#include "ctab_dds.h"  // generated from schemas/ctab_dds.idl: kMaxRobots

namespace ctab::dds {

namespace {

std::string Hex(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string Box(const std::array<double, 6>& w) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "[%.17g %.17g %.17g] .. [%.17g %.17g %.17g]", w[0], w[1], w[2],
                w[3], w[4], w[5]);
  return buf;
}

}  // namespace

CellModel ModelOf(const LoadedTable& t, const std::string& source) {
  CellModel m;
  m.config_hash = t.config_hash;
  m.full = true;
  m.grid = t.grid;
  m.robot_names = t.robot_names;
  m.workspaces = t.workspaces;
  m.source = source;
  return m;
}

std::string ModelMismatch(const LoadedTable& t, const CellModel& m) {
  const std::string of = " (the model of " + m.source + ")";
  if (t.config_hash != m.config_hash) {
    return "config hash " + Hex(t.config_hash) + " != " + Hex(m.config_hash) + of;
  }
  if (!m.full) return "";
  if (t.grid != m.grid) {
    return "grid " + std::to_string(t.grid[0]) + "x" + std::to_string(t.grid[1]) + "x" +
           std::to_string(t.grid[2]) + " != " + std::to_string(m.grid[0]) + "x" +
           std::to_string(m.grid[1]) + "x" + std::to_string(m.grid[2]) + of;
  }
  if (t.robot_names.size() != m.robot_names.size()) {
    return "robot count " + std::to_string(t.robot_names.size()) + " != " +
           std::to_string(m.robot_names.size()) + of;
  }
  for (size_t r = 0; r < t.robot_names.size(); ++r) {
    if (t.robot_names[r] != m.robot_names[r]) {
      return "robot " + std::to_string(r) + " is '" + t.robot_names[r] + "', not '" +
             m.robot_names[r] + "'" + of;
    }
    // Bit for bit: the same doubles give the same cells on every path.
    if (std::memcmp(t.workspaces[r].data(), m.workspaces[r].data(), sizeof(double) * 6) != 0) {
      return "robot '" + t.robot_names[r] + "' workspace " + Box(t.workspaces[r]) + " != " +
             Box(m.workspaces[r]) + of;
    }
  }
  return "";
}

Result<CellModel> ParseExpectedModel(const std::string& value) {
  std::string hex = value;
  if (hex.size() > 2 && hex[0] == '0' && (hex[1] == 'x' || hex[1] == 'X')) hex = hex.substr(2);
  if (hex.size() == 16 && hex.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos) {
    CellModel m;
    m.config_hash = std::strtoull(hex.c_str(), nullptr, 16);
    m.source = "config hash " + Hex(m.config_hash);
    return m;
  }
  std::ifstream in(value, std::ios::binary);
  if (!in) {
    return Status::InvalidArgument("--expect-config " + value +
                                   ": neither a config hash (16 hex digits) nor a readable file");
  }
  char magic[8] = {};
  in.read(magic, sizeof magic);
  if (in.gcount() != 8 || std::memcmp(magic, "CTABTBL\x1a", 8) != 0) {
    return Status::InvalidArgument(
        "--expect-config " + value +
        ": not a table; ctab serve does not load cell YAML (it links only the runtime and "
        "DDS): give the config hash (ctab info TABLE prints it) or a table built from the config");
  }
  ctab_table* t = nullptr;
  const int rc = ctab_open(value.c_str(), &t);
  if (rc != 0) {
    return Status::Corrupt("--expect-config " + value + ": " + ctab_strerror(rc) + " " +
                           ctab_last_error_detail());
  }
  std::unique_ptr<LoadedTable> lt = MakeLoadedTable(t, 0, 0);
  return ModelOf(*lt, value);
}

std::string ServableMismatch(const LoadedTable& t, const CellModel* model) {
  std::string m = RobotCountMismatch(t);
  if (!m.empty()) return m;
  return model != nullptr ? ModelMismatch(t, *model) : "";
}

bool VersionTooFarAhead(uint64_t version, uint64_t live_version, uint64_t now_ms,
                        uint64_t max_jump) {
  const uint64_t base = live_version > now_ms ? live_version : now_ms;
  return version > base && version - base > max_jump;
}

std::string RobotMismatch(const LoadedTable& next, const LoadedTable& live) {
  if (next.robot_count() != live.robot_count()) {
    return "robot count " + std::to_string(next.robot_count()) + " != live table's " +
           std::to_string(live.robot_count());
  }
  for (int r = 0; r < next.robot_count(); ++r) {
    if (next.robot_names[r] != live.robot_names[r]) {
      return "robot " + std::to_string(r) + " is '" + next.robot_names[r] +
             "', live table has '" + live.robot_names[r] + "'";
    }
  }
  return "";
}

std::string RobotCountMismatch(const LoadedTable& t) {
  // A query holds 3 * kMaxRobots coordinates: a table of more robots would
  // be answered from the wrong ones.
  if (t.robot_count() > static_cast<int>(ctab_dds_kMaxRobots)) {
    return "table has " + std::to_string(t.robot_count()) + " robots; a DDS query carries at most " +
           std::to_string(ctab_dds_kMaxRobots);
  }
  return "";
}

VersionDecision CheckVersion(const VersionCandidate& c, const std::string& server_cell,
                             const LoadedTable* live, const CellModel* model,
                             const VersionLimits& limits, uint64_t now_ms,
                             const trust::TrustedKeys* trusted) {
  VersionDecision d;
  std::string v = "version " + std::to_string(c.version) + ": ";
  if (c.cell != server_cell) {
    d.reason = v + "for cell '" + c.cell + "', this server serves '" + server_cell + "'";
    return d;
  }
  if (live != nullptr) {
    if (c.version == live->version && c.content_hash == live->content_hash) {
      d.verdict = Verdict::kAlreadyLive;
      d.reason = v + "already live";
      return d;
    }
    if (c.version <= live->version) {
      d.reason = v + "not newer than live version " + std::to_string(live->version);
      return d;
    }
  }
  // With trusted keys: the claims first (no digest, no open), so an
  // unsigned, unknown-key, replayed or moved version costs nothing.
  const trust::Expected expected{server_cell, c.version, std::nullopt};
  if (trusted != nullptr) {
    trust::SignatureCheck claims = trust::CheckClaims(*trusted, c.signature, expected);
    if (!claims.valid()) {
      d.reason = v + claims.reason + (claims.state == trust::SignatureState::kNone
                                          ? " (this server accepts signed versions only)"
                                          : "");
      return d;
    }
  }
  // An unsigned jump would block every honest version after it; a signed
  // one is the signer's decision, except to the largest number, which no
  // version could follow.
  if (trusted == nullptr && VersionTooFarAhead(c.version, live != nullptr ? live->version : 0,
                                               now_ms, limits.max_version_jump)) {
    d.reason = v + "more than " + std::to_string(limits.max_version_jump) +
               " ahead of the live version and the clock (ms since the epoch)";
    return d;
  }
  if (c.version == UINT64_MAX) {
    d.reason = v + "the largest version number: no version could follow it";
    return d;
  }
  if (c.bytes == nullptr || c.size == 0) {
    d.reason = v + "empty table bytes";
    return d;
  }
  if (c.size > limits.max_table_bytes) {
    d.reason = v + std::to_string(c.size) + " bytes, more than the limit of " +
               std::to_string(limits.max_table_bytes);
    return d;
  }
  // The signature over the digest of the bytes, before the table parser
  // sees them.
  bool model_change = false;
  uint64_t signed_config_hash = 0;
  if (trusted != nullptr) {
    trust::SignatureCheck sig = trust::VerifyTableSignature(*trusted, c.signature, c.bytes, c.size,
                                                            expected);
    if (!sig.valid()) {
      d.reason = v + sig.reason;
      return d;
    }
    d.signer = trust::KeyIdHex(sig.signer->id);
    model_change = sig.signature.statement.model_change;
    signed_config_hash = sig.signature.statement.config_hash;
  }
  ctab_table* t = nullptr;
  int rc = ctab_open_memory(c.bytes, c.size, &t);
  if (rc != 0) {
    const char* detail = ctab_last_error_detail();
    d.reason = v + "open failed: " + ctab_strerror(rc) +
               (detail != nullptr && detail[0] != '\0' ? std::string(" (") + detail + ")" : "");
    return d;
  }
  std::unique_ptr<LoadedTable> next = MakeLoadedTable(t, c.version, c.size);
  if (next->content_hash != c.content_hash) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "content hash %016llx != announced %016llx",
                  static_cast<unsigned long long>(next->content_hash),
                  static_cast<unsigned long long>(c.content_hash));
    d.reason = v + buf;
    return d;
  }
  if (next->cell != server_cell) {
    d.reason = v + "table is for cell '" + next->cell + "', this server serves '" + server_cell + "'";
    return d;
  }
  if (trusted != nullptr && next->config_hash != signed_config_hash) {
    d.reason = v + "signed for config hash " + Hex(signed_config_hash) + ", the table has " +
               Hex(next->config_hash);
    return d;
  }
  std::string m = RobotCountMismatch(*next);
  if (m.empty()) {
    std::string model_m = model != nullptr ? ModelMismatch(*next, *model) : "";
    if (model_m.empty() && model == nullptr && live != nullptr) model_m = RobotMismatch(*next, *live);
    if (!model_m.empty()) {
      if (model_change) {
        d.model_change = true;  // signed as a change of the model: allowed
      } else {
        m = model_m + (trusted != nullptr ? "; not signed as a model change" : "");
      }
    }
  }
  if (!m.empty()) {
    d.reason = v + m;
    return d;
  }
  d.verdict = Verdict::kAccept;
  d.table = std::move(next);
  return d;
}

}  // namespace ctab::dds
