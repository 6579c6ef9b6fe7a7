#include "common/trust/trusted_keys.h"

#include <algorithm>
#include <filesystem>

namespace ctab::trust {

namespace fs = std::filesystem;

Result<TrustedKeys> TrustedKeys::Load(const std::string& path) {
  std::error_code ec;
  std::vector<std::string> files;
  if (fs::is_directory(path, ec)) {
    for (const auto& e : fs::directory_iterator(path, ec)) {
      if (e.path().extension() == ".pub") files.push_back(e.path().string());
    }
    if (ec) return Status::IoError(path + ": " + ec.message());
    std::sort(files.begin(), files.end());
    if (files.empty()) return Status::InvalidArgument(path + ": no .pub key in the directory");
    if (files.size() > kMaxTrustedKeys) {
      return Status::InvalidArgument(path + ": " + std::to_string(files.size()) +
                                     " .pub files, more than " + std::to_string(kMaxTrustedKeys));
    }
  } else {
    files.push_back(path);
  }
  TrustedKeys t;
  t.source_ = path;
  for (const std::string& f : files) {
    auto k = ReadPublicKey(f);
    if (!k.ok()) return k.status();
    if (t.Find(k->id) == nullptr) t.keys_.push_back(std::move(*k));
  }
  return t;
}

TrustedKeys TrustedKeys::Of(std::vector<PublicKey> keys) {
  TrustedKeys t;
  t.keys_ = std::move(keys);
  t.source_ = "memory";
  return t;
}

const PublicKey* TrustedKeys::Find(const KeyId& id) const {
  for (const PublicKey& k : keys_) {
    if (k.id == id) return &k;
  }
  return nullptr;
}

std::string TrustedKeys::Describe() const {
  std::string s = std::to_string(keys_.size()) + (keys_.size() == 1 ? " key (" : " keys (");
  for (size_t i = 0; i < keys_.size(); ++i) s += (i ? ", " : "") + KeyIdHex(keys_[i].id);
  return s + ") from " + source_;
}

}  // namespace ctab::trust
