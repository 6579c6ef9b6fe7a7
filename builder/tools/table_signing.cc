#include "builder/tools/table_signing.h"

#include "common/atomic_file.h"
#include "common/trust/keys.h"
#include "common/trust/sign_verify.h"
#include "ctab/ctab.h"

namespace ctab {

Result<std::string> SignTableBytes(const std::string& bytes, const std::string& cell,
                                   uint64_t version, bool model_change,
                                   const std::string& key_path) {
  ctab_table* t = nullptr;
  const int rc = ctab_open_memory(bytes.data(), bytes.size(), &t);
  if (rc != 0) {
    return Status::Corrupt(std::string("table does not open: ") + ctab_strerror(rc) + " " +
                           ctab_last_error_detail());
  }
  const std::string table_cell = ctab_cell_name(t) != nullptr ? ctab_cell_name(t) : "";
  const uint64_t config_hash = ctab_config_hash(t);
  ctab_close(t);
  if (table_cell != cell) {
    return Status::Mismatch("table is for cell '" + table_cell + "', not '" + cell + "'");
  }
  auto key = trust::ReadSecretKey(key_path);
  if (!key.ok()) return key.status();
  auto sig = trust::SignTable(*key, bytes.data(), bytes.size(), cell, version, config_hash,
                              model_change);
  if (!sig.ok()) return sig.status();
  return trust::FormatSignature(*sig);
}

Status WriteSignatureFile(const std::string& path, const std::string& text) {
  return WriteFileAtomically(path, text);
}

}  // namespace ctab
