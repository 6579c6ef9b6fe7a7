#include "runtime/src/file_bytes.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "ctab/ctab.h"
#include "runtime/src/huge_pages.h"

namespace ctab::rt {

FileBytes::~FileBytes() {
  if (data_ == nullptr) return;
  if (mapped_) {
    ::munmap(data_, size_);
  } else if (huge_) {
    FreeHuge(data_, size_);
  } else {
    std::free(data_);
  }
}

int FileBytes::AllocAligned(size_t size, std::string* detail) {
  // aligned_alloc needs a size that is a multiple of the alignment; at least
  // one block so an empty file still gets a valid pointer.
  const size_t rounded = (size + 63) / 64 * 64 + 64;
  data_ = static_cast<uint8_t*>(std::aligned_alloc(64, rounded));
  if (data_ == nullptr) {
    *detail = "out of memory for " + std::to_string(size) + " bytes";
    return CTAB_E_NOMEM;
  }
  size_ = size;
  mapped_ = false;
  return 0;
}

int FileBytes::CopyFrom(const void* data, size_t size, std::string* detail) {
  int rc = AllocAligned(size, detail);
  if (rc != 0) return rc;
  if (size > 0) std::memcpy(data_, data, size);
  return 0;
}

int FileBytes::OpenFile(const std::string& path, std::string* detail) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    *detail = path + ": " + std::strerror(errno);
    return CTAB_E_IO;
  }
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    *detail = path + ": not a regular file";
    ::close(fd);
    return CTAB_E_IO;
  }
  const size_t size = static_cast<size_t>(st.st_size);
  if (size > 0) {
    void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m != MAP_FAILED) {
      ::close(fd);
      if (size >= kHugePageMin) {
        void* h = AllocHuge(size);
        if (h != nullptr) {
          std::memcpy(h, m, size);
          ::munmap(m, size);
          data_ = static_cast<uint8_t*>(h);
          size_ = size;
          huge_ = true;
          return 0;
        }
      }
      data_ = static_cast<uint8_t*>(m);
      size_ = size;
      mapped_ = true;
      return 0;
    }
  }
  // mmap failed (or an empty file): read it.
  int rc = AllocAligned(size, detail);
  if (rc != 0) {
    ::close(fd);
    return rc;
  }
  size_t done = 0;
  while (done < size) {
    ssize_t r = ::read(fd, data_ + done, size - done);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      *detail = path + ": read failed: " + (r < 0 ? std::strerror(errno) : "unexpected end of file");
      ::close(fd);
      return CTAB_E_IO;
    }
    done += static_cast<size_t>(r);
  }
  ::close(fd);
  return 0;
}

}  // namespace ctab::rt
