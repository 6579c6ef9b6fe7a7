// The bytes of a table file, kept alive for the table's lifetime: a
// read-only private mmap, or (when mmap is not possible, and for
// ctab_open_memory) a 64-byte-aligned heap copy, so the in-place u64 arrays
// are aligned either way. Files of 2 MiB and more are copied from the
// mapping into anonymous huge-page memory (huge_pages.h): file mappings get
// 4 KiB pages, and TLB misses then dominate the query. Table files are
// immutable (writers replace them by rename), so a mapping never changes
// under a reader.
#ifndef CTAB_RUNTIME_SRC_FILE_BYTES_H_
#define CTAB_RUNTIME_SRC_FILE_BYTES_H_

#include <cstddef>
#include <cstdint>
#include <string>

namespace ctab::rt {

class FileBytes {
 public:
  FileBytes() = default;
  ~FileBytes();
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  // Maps `path` (falls back to reading it). 0, CTAB_E_IO or CTAB_E_NOMEM;
  // *detail names the failure.
  int OpenFile(const std::string& path, std::string* detail);
  // Copies `size` bytes. 0 or CTAB_E_NOMEM.
  int CopyFrom(const void* data, size_t size, std::string* detail);

  const uint8_t* data() const { return data_; }
  uint64_t size() const { return size_; }
  bool mapped() const { return mapped_; }

 private:
  int AllocAligned(size_t size, std::string* detail);
  uint8_t* data_ = nullptr;
  uint64_t size_ = 0;
  bool mapped_ = false;  // file mapping: munmap(data_, size_)
  bool huge_ = false;    // anonymous huge-page copy: FreeHuge(data_, size_)
};

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_FILE_BYTES_H_
