#include "runtime/dds/table_cache.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "common/atomic_file.h"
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

// Temporary files: ".tmp.<cell>.<pid>.<random>".
std::string TableCache::TempPath() const {
  return (fs::path(dir_) /
          (".tmp." + cell_ + "." + std::to_string(::getpid()) + "." + std::to_string(RandomId())))
      .string();
}

namespace {

// Reads the file back and compares it with what was written.
Status VerifyWritten(const std::string& path, const void* bytes, size_t size) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(path + ": reopen: " + std::strerror(errno));
  const char* want = static_cast<const char*>(bytes);
  char buf[1 << 16];
  size_t at = 0;
  Status s = Status::Ok();
  for (;;) {
    ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      s = Status::IoError(path + ": read back: " + std::strerror(errno));
      break;
    }
    if (n == 0) break;
    if (at + static_cast<size_t>(n) > size || std::memcmp(buf, want + at, static_cast<size_t>(n)) != 0) {
      s = Status::Corrupt(path + ": read back differs from the bytes written at offset " +
                          std::to_string(at));
      break;
    }
    at += static_cast<size_t>(n);
  }
  ::close(fd);
  if (s.ok() && at != size) {
    s = Status::Corrupt(path + ": read back " + std::to_string(at) + " of " + std::to_string(size) +
                        " bytes");
  }
  return s;
}

}  // namespace

Status TableCache::Store(uint64_t version, const void* bytes, size_t size) {
  // Stored durably and read back before it gets its entry name: a version
  // is never live from a cache file that does not hold its bytes.
  AtomicWriteHooks hooks;
  hooks.temp_name = [this] { return TempPath(); };
  hooks.verify = [&](const std::string& tmp) { return VerifyWritten(tmp, bytes, size); };
  Status s = WriteFileAtomically(EntryPath(version),
                                 std::string_view(static_cast<const char*>(bytes), size),
                                 FileSync::kDurable, hooks);
  if (!s.ok()) return s;
  // Prune the oldest entries beyond keep_, never the live one or this one.
  std::vector<uint64_t> versions = Versions();
  int excess = static_cast<int>(versions.size()) - keep_;
  for (size_t i = 0; i < versions.size() && excess > 0; ++i) {
    if ((has_live_ && versions[i] == live_version_) || versions[i] == version) continue;
    std::error_code ec;
    fs::remove(EntryPath(versions[i]), ec);
    --excess;
  }
  return Status::Ok();
}

void TableCache::RemoveStaleTemps(std::vector<std::string>* notes) const {
  const std::string prefix = ".tmp." + cell_ + ".";
  std::error_code ec;
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // <pid>.<random>: a file of a process that still runs is in use.
    const std::string rest = name.substr(prefix.size());
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    const bool named = end != rest.c_str() && *end == '.' && pid > 0;
    if (named && pid != ::getpid() && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) {
      continue;
    }
    stale.push_back(e.path());
  }
  for (const fs::path& p : stale) {
    std::error_code size_ec, rm_ec;
    const uintmax_t bytes = fs::file_size(p, size_ec);
    fs::remove(p, rm_ec);
    if (notes == nullptr) continue;
    if (rm_ec) {
      notes->push_back(p.string() + ": stale temporary file, cannot remove: " + rm_ec.message());
    } else {
      notes->push_back(p.string() + ": stale temporary file removed (" +
                       (size_ec ? std::string("size unknown") : std::to_string(bytes) + " bytes") +
                       ")");
    }
  }
}

Status TableCache::CheckWritable() const {
  const std::string tmp = TempPath();
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError(dir_ + ": not writable: " + std::strerror(errno));
  static const char kZeros[4096] = {};
  Status s = WriteAll(fd, kZeros, sizeof kZeros, tmp);
  if (s.ok() && ::fsync(fd) != 0) s = Status::IoError(tmp + ": fsync: " + std::strerror(errno));
  if (::close(fd) != 0 && s.ok()) s = Status::IoError(tmp + ": close: " + std::strerror(errno));
  ::unlink(tmp.c_str());
  if (!s.ok()) return Status::IoError(dir_ + ": not writable: " + s.message());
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
