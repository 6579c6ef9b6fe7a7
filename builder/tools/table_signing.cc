#include "builder/tools/table_signing.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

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
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      return Status::IoError(tmp + ": cannot write");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    return Status::IoError(path + ": rename: " + std::strerror(e));
  }
  return Status::Ok();
}

}  // namespace ctab
