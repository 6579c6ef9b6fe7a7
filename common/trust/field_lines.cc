#include "common/trust/field_lines.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace ctab::trust {

Result<std::string> ReadBoundedFile(const std::string& path, size_t max_bytes) {
  if (max_bytes == SIZE_MAX) --max_bytes;  // room for the one byte too many
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(path + ": " + std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) == 0 && st.st_size > 0 && static_cast<uint64_t>(st.st_size) > max_bytes) {
    ::close(fd);
    return Status::Corrupt(path + ": " + std::to_string(st.st_size) + " bytes, more than " +
                           std::to_string(max_bytes));
  }
  std::string out;
  if (st.st_size > 0) out.reserve(static_cast<size_t>(st.st_size));
  // Read until end of file (the size may change under us): never more than
  // max_bytes + 1 bytes, so a growing file is refused, not truncated.
  size_t used = 0;
  for (;;) {
    const size_t chunk = std::min<size_t>(size_t{1} << 20, max_bytes + 1 - used);
    out.resize(used + chunk);
    const ssize_t n = ::read(fd, out.data() + used, chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      return Status::IoError(path + ": read: " + std::strerror(e));
    }
    used += static_cast<size_t>(n);
    if (used > max_bytes) {
      ::close(fd);
      return Status::Corrupt(path + ": more than " + std::to_string(max_bytes) + " bytes");
    }
    if (n == 0) break;
  }
  ::close(fd);
  out.resize(used);
  return out;
}

bool IsPrintableText(std::string_view s, size_t max_size) {
  if (s.size() > max_size) return false;
  for (char c : s) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

Result<std::vector<std::string>> ParseFieldLines(std::string_view text, std::string_view header,
                                                 const std::vector<std::string_view>& names,
                                                 size_t max_bytes, const std::string& what) {
  if (text.size() > max_bytes) {
    return Status::Corrupt(what + ": " + std::to_string(text.size()) + " bytes, more than " +
                           std::to_string(max_bytes));
  }
  if (text.empty() || text.back() != '\n') {
    return Status::Corrupt(what + ": empty or not ending in a newline (truncated?)");
  }
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  if (lines.size() != names.size() + 1) {
    return Status::Corrupt(what + ": " + std::to_string(lines.size()) + " lines, expected " +
                           std::to_string(names.size() + 1));
  }
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!IsPrintableText(lines[i], max_bytes)) {
      return Status::Corrupt(what + ": line " + std::to_string(i + 1) +
                             " holds a byte outside printable ASCII");
    }
  }
  if (lines[0] != header) {
    return Status::Corrupt(what + ": line 1 is not '" + std::string(header) + "'");
  }
  std::vector<std::string> values;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string_view line = lines[i + 1];
    const std::string prefix = std::string(names[i]) + " ";
    if (line.substr(0, prefix.size()) != prefix) {
      return Status::Corrupt(what + ": line " + std::to_string(i + 2) + " is not '" +
                             std::string(names[i]) + " ...'");
    }
    values.emplace_back(line.substr(prefix.size()));
  }
  return values;
}

}  // namespace ctab::trust
