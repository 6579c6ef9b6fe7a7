#include "runtime/dds/signed_tables.h"

#include <cstdio>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/trust/field_lines.h"
#include "common/trust/sign_verify.h"

namespace ctab::dds {

namespace fs = std::filesystem;

namespace {


std::string Hex(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

std::string EntrySignaturePath(const TableCache& cache, uint64_t version) {
  return cache.EntryPath(version) + ".sig";
}

Status StoreEntrySignature(const TableCache& cache, uint64_t version, std::string_view signature) {
  const std::string path = EntrySignaturePath(cache, version);
  // Durable like the entry itself (file and directory synced), so a live
  // version never loses its signature to a crash.
  CTAB_RETURN_IF_ERROR(WriteFileAtomically(path, signature));
  // Signatures (and temporary files a crash left) of this cell's entries
  // pruned since: "<cell>.v<20 digits>.ctab.sig[.tmp...]" without its entry.
  const std::string own_entry = cache.EntryPath(version);
  const std::string entry0 = fs::path(cache.EntryPath(0)).filename().string();
  const std::string prefix = entry0.substr(0, entry0.size() - 25);  // "<cell>.v"
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // The signature, or a temporary file of it (WriteFileAtomically names
    // them "<path>.tmp.<pid>.<n>"; earlier servers "<path>.tmp").
    const size_t base = prefix.size() + 20;
    const bool sig = name.size() == base + 9 && name.compare(base, 9, ".ctab.sig") == 0;
    const bool tmp = name.size() >= base + 13 && name.compare(base, 13, ".ctab.sig.tmp") == 0 &&
                     (name.size() == base + 13 || name[base + 13] == '.');
    if (!sig && !tmp) continue;
    const fs::path entry = e.path().parent_path() / name.substr(0, prefix.size() + 25);
    if (entry.string() != own_entry && !fs::exists(entry, ec)) fs::remove(e.path(), ec);
  }
  return Status::Ok();
}

namespace {

// "" and the table if entry `version` may serve, else the reason.
std::string CheckSignedEntry(const trust::TrustedKeys& trusted, const TableCache& cache,
                             const std::string& cell, uint64_t version, uint64_t max_bytes,
                             const CellModel* model, std::unique_ptr<LoadedTable>* out,
                             std::string* signer) {
  const std::string path = cache.EntryPath(version);
  auto sig = trust::ReadBoundedFile(path + ".sig", trust::kMaxSignatureFileBytes);
  if (!sig.ok()) return "no usable signature beside it (" + sig.status().message() + ")";
  const trust::Expected expected{cell, version, std::nullopt};
  // The claims first: no need to read a large entry for a wrong signature.
  trust::SignatureCheck c = trust::CheckClaims(trusted, *sig, expected);
  if (!c.valid()) return c.reason;
  auto bytes = trust::ReadBoundedFile(path, max_bytes);
  if (!bytes.ok()) return bytes.status().message();
  c = trust::VerifyTableSignature(trusted, *sig, bytes->data(), bytes->size(), expected);
  if (!c.valid()) return c.reason;
  ctab_table* raw = nullptr;
  const int rc = ctab_open_memory(bytes->data(), bytes->size(), &raw);
  if (rc != 0) return std::string("open failed: ") + ctab_strerror(rc);
  std::unique_ptr<LoadedTable> lt = MakeLoadedTable(raw, version, bytes->size());
  const trust::Statement& st = c.signature.statement;
  if (lt->cell != cell) return "table is for cell '" + lt->cell + "'";
  if (lt->config_hash != st.config_hash) {
    return "signed for config hash " + Hex(st.config_hash) + ", the table has " +
           Hex(lt->config_hash);
  }
  std::string m = RobotCountMismatch(*lt);
  if (m.empty() && model != nullptr && !st.model_change) {
    m = ModelMismatch(*lt, *model);
    if (!m.empty()) m += "; not signed as a model change";
  }
  if (!m.empty()) return m;
  *signer = trust::KeyIdHex(c.signer->id);
  *out = std::move(lt);
  return "";
}

}  // namespace

Result<std::unique_ptr<LoadedTable>> LoadNewestSignedEntry(const trust::TrustedKeys& trusted,
                                                           const TableCache& cache,
                                                           const std::string& cell,
                                                           uint64_t max_bytes,
                                                           const CellModel* model,
                                                           std::vector<std::string>* notes,
                                                           std::string* signer) {
  const std::vector<uint64_t> versions = cache.Versions();
  for (auto it = versions.rbegin(); it != versions.rend(); ++it) {
    std::unique_ptr<LoadedTable> lt;
    std::string who;
    const std::string why = CheckSignedEntry(trusted, cache, cell, *it, max_bytes, model, &lt, &who);
    if (why.empty()) {
      if (signer != nullptr) *signer = who;
      return lt;
    }
    if (notes != nullptr) notes->push_back(cache.EntryPath(*it) + ": " + why + ", skipped");
  }
  return Status::NotFound("no usable signed cache entry for cell '" + cell + "'");
}

Result<std::unique_ptr<LoadedTable>> OpenSignedTable(const trust::TrustedKeys& trusted,
                                                     const std::string& path,
                                                     const std::string& cell, uint64_t max_bytes,
                                                     std::string* signer) {
  const std::string sig_path = trust::DefaultSignaturePath(path);
  auto sig = trust::ReadBoundedFile(sig_path, trust::kMaxSignatureFileBytes);
  if (!sig.ok()) {
    return Status::Mismatch(path + ": --trust needs its signature " + sig_path + " (" +
                            sig.status().message() + ")");
  }
  auto bytes = trust::ReadBoundedFile(path, max_bytes);
  if (!bytes.ok()) return bytes.status();
  const trust::SignatureCheck c =
      trust::VerifyTableSignature(trusted, *sig, bytes->data(), bytes->size(), {cell, {}, {}});
  if (!c.valid()) return Status::Mismatch(path + ": signature " + sig_path + ": " + c.reason);
  const trust::Statement& st = c.signature.statement;
  ctab_table* raw = nullptr;
  const int rc = ctab_open_memory(bytes->data(), bytes->size(), &raw);
  if (rc != 0) {
    return Status::Corrupt(path + ": " + ctab_strerror(rc) + " " + ctab_last_error_detail());
  }
  std::unique_ptr<LoadedTable> lt = MakeLoadedTable(raw, st.version, bytes->size());
  if (lt->config_hash != st.config_hash) {
    return Status::Mismatch(path + ": signed for config hash " + Hex(st.config_hash) +
                            ", the table has " + Hex(lt->config_hash));
  }
  if (signer != nullptr) *signer = trust::KeyIdHex(c.signer->id);
  return lt;
}

}  // namespace ctab::dds
