// Temporary file, write, fsync, rename, fsync the directory (atomic_file.h).
#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace ctab {
namespace {

std::string DirectoryOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

Status Fail(const std::string& path, const std::string& step, int err) {
  return Status::IoError(path + ": " + step + ": " + std::strerror(err));
}

}  // namespace

Status WriteFileAtomically(const std::string& path, std::string_view bytes, FileSync sync) {
  return WriteFileAtomically(path, bytes, sync, AtomicWriteHooks{});
}

Status WriteFileAtomically(const std::string& path, std::string_view bytes, FileSync sync,
                           const AtomicWriteHooks& hooks) {
  if (path.empty() || path.back() == '/') {
    return Status::IoError("'" + path + "': cannot write a file: no file name");
  }
  const std::string dir = DirectoryOf(path);
  // A per-call counter besides the pid: two threads writing the same path
  // never open the same temporary file; O_EXCL skips a stale one left by a
  // crashed process that had the same pid.
  static std::atomic<unsigned> counter{0};
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = hooks.temp_name ? hooks.temp_name()
                          : path + ".tmp." + std::to_string(::getpid()) + "." +
                                std::to_string(counter++);
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    return Fail(path, "cannot create a temporary file in " + dir, errno);
  }
  auto fail_unlinking = [&](const std::string& step, int err) {
    ::unlink(tmp.c_str());
    return Fail(path, step, err);
  };
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      return fail_unlinking("write " + tmp, e);
    }
    done += static_cast<size_t>(w);
  }
  if (sync == FileSync::kDurable && ::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    return fail_unlinking("fsync " + tmp, e);
  }
  if (::close(fd) != 0) return fail_unlinking("close " + tmp, errno);
  if (hooks.verify) {
    Status v = hooks.verify(tmp);
    if (!v.ok()) {
      ::unlink(tmp.c_str());
      return v;
    }
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) return fail_unlinking("rename " + tmp, errno);
  if (sync == FileSync::kNoSync) return Status::Ok();
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return Fail(path, "written, but cannot open directory " + dir + " to fsync it", errno);
  const int rc = ::fsync(dfd);
  const int e = errno;
  ::close(dfd);
  if (rc != 0) return Fail(path, "written, but fsync of directory " + dir + " failed", e);
  return Status::Ok();
}

}  // namespace ctab
