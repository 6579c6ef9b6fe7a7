#include "runtime/dds/table_cache.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "runtime/dds/dds_env.h"

namespace ctab::dds {

namespace fs = std::filesystem;

TableCache::TableCache(std::string dir, std::string cell, int keep)
    : dir_(std::move(dir)), cell_(std::move(cell)), keep_(keep < 1 ? 1 : keep) {}

Status TableCache::Init() {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) return Status::IoError("cache dir " + dir_ + ": " + ec.message());
  return Status::Ok();
}

std::string TableCache::EntryPath(uint64_t version) const {
  char v[32];
  std::snprintf(v, sizeof v, "%020llu", static_cast<unsigned long long>(version));
  return (fs::path(dir_) / (cell_ + ".v" + v + ".ctab")).string();
}

std::vector<uint64_t> TableCache::Versions() const {
  std::vector<uint64_t> out;
  std::error_code ec;
  const std::string prefix = cell_ + ".v";
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    std::string name = e.path().filename().string();
    // prefix + 20 digits + ".ctab"
    if (name.size() != prefix.size() + 20 + 5 || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - 5, 5, ".ctab") != 0) {
      continue;
    }
    std::string digits = name.substr(prefix.size(), 20);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    out.push_back(std::strtoull(digits.c_str(), nullptr, 10));
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

Status WriteAll(int fd, const void* data, size_t size, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::IoError(path + ": write: " + std::strerror(errno));
    }
    p += n;
    size -= static_cast<size_t>(n);
  }
  return Status::Ok();
}

}  // namespace

Status TableCache::Store(uint64_t version, const void* bytes, size_t size) {
  std::string final_path = EntryPath(version);
  std::string tmp = (fs::path(dir_) / (".tmp." + cell_ + "." + std::to_string(::getpid()) + "." +
                                       std::to_string(RandomId())))
                        .string();
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError(tmp + ": open: " + std::strerror(errno));
  Status s = WriteAll(fd, bytes, size, tmp);
  if (s.ok() && ::fsync(fd) != 0) s = Status::IoError(tmp + ": fsync: " + std::strerror(errno));
  if (::close(fd) != 0 && s.ok()) s = Status::IoError(tmp + ": close: " + std::strerror(errno));
  if (s.ok() && ::rename(tmp.c_str(), final_path.c_str()) != 0) {
    s = Status::IoError(final_path + ": rename: " + std::strerror(errno));
  }
  if (!s.ok()) {
    ::unlink(tmp.c_str());
    return s;
  }
  // Make the rename itself durable.
  int dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  std::vector<uint64_t> versions = Versions();
  while (static_cast<int>(versions.size()) > keep_) {
    std::error_code ec;
    fs::remove(EntryPath(versions.front()), ec);
    versions.erase(versions.begin());
  }
  return Status::Ok();
}

Result<std::unique_ptr<LoadedTable>> TableCache::LoadNewest(std::vector<std::string>* notes,
                                                            const EntryCheck& check) const {
  std::vector<uint64_t> versions = Versions();
  for (auto it = versions.rbegin(); it != versions.rend(); ++it) {
    std::string path = EntryPath(*it);
    std::error_code size_ec;
    const uintmax_t bytes = fs::file_size(path, size_ec);
    if (!size_ec && bytes > max_entry_bytes_) {
      if (notes) {
        notes->push_back(path + ": " + std::to_string(bytes) + " bytes, more than the limit of " +
                         std::to_string(max_entry_bytes_) + ", skipped");
      }
      continue;
    }
    ctab_table* t = nullptr;
    int rc = ctab_open(path.c_str(), &t);
    if (rc != 0) {
      if (notes) notes->push_back(path + ": " + ctab_strerror(rc) + ", skipped");
      continue;
    }
    std::error_code ec;
    size_t size = static_cast<size_t>(fs::file_size(path, ec));
    std::unique_ptr<LoadedTable> lt = MakeLoadedTable(t, *it, ec ? 0 : size);
    if (lt->cell != cell_) {
      if (notes) notes->push_back(path + ": table is for cell '" + lt->cell + "', skipped");
      continue;
    }
    if (check) {
      const std::string why = check(*lt);
      if (!why.empty()) {
        if (notes) notes->push_back(path + ": " + why + ", skipped");
        continue;
      }
    }
    return lt;
  }
  return Status::NotFound("no usable cache entry for cell '" + cell_ + "' in " + dir_);
}

}  // namespace ctab::dds
