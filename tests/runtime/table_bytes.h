// Test helpers that edit table file bytes on purpose: locate sections and
// fields, and Reseal() (recompute every checksum and the content hash) so a
// structural lie reaches the check meant to catch it instead of a checksum.
#ifndef CTAB_TESTS_RUNTIME_TABLE_BYTES_H_
#define CTAB_TESTS_RUNTIME_TABLE_BYTES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/le_coding.h"
#include "common/format/table_format.h"
#include "common/xxhash64.h"

namespace ctab::testing {

struct RawSection {
  uint32_t kind, pair;
  uint64_t offset, size;
  size_t entry;  // byte offset of its directory entry
};

inline uint64_t FooterAt(const std::string& b) { return b.size() - format::kFooterSize; }

// The directory entries, as far as they lie inside the file (a mutated
// footer may point anywhere).
inline std::vector<RawSection> RawSections(const std::string& b) {
  std::vector<RawSection> out;
  if (b.size() < format::kFooterSize) return out;
  const uint64_t f = FooterAt(b);
  const uint64_t dir = LoadU64(b.data() + f + format::kFtrDirectoryOffset);
  const uint32_t n = LoadU32(b.data() + f + format::kFtrSectionCount);
  for (uint32_t i = 0; i < n; ++i) {
    if (dir > f || 32ull * (i + 1) > f - dir) break;
    const size_t e = dir + 32 * i;
    out.push_back({LoadU32(b.data() + e), LoadU32(b.data() + e + 4), LoadU64(b.data() + e + 8),
                   LoadU64(b.data() + e + 16), e});
  }
  return out;
}

inline const RawSection* FindSection(const std::vector<RawSection>& s, uint32_t kind,
                                     uint32_t pair) {
  for (const RawSection& r : s) {
    if (r.kind == kind && r.pair == pair) return &r;
  }
  return nullptr;
}

// Recomputes header, section, directory, content and footer checksums
// from the (possibly edited) directory and footer fields.
inline void Reseal(std::string* b) {
  if (b->size() < format::kHeaderSize + format::kFooterSize) return;
  StoreU64At(b, format::kHdrChecksum, Xxh64(b->data(), format::kHdrChecksum));
  const uint64_t f = FooterAt(*b);
  for (const RawSection& s : RawSections(*b)) {
    if (s.offset <= b->size() && s.size <= b->size() - s.offset) {
      StoreU64At(b, s.entry + 24, Xxh64(b->data() + s.offset, s.size));
    }
  }
  const uint64_t dir = LoadU64(b->data() + f + format::kFtrDirectoryOffset);
  const uint32_t n = LoadU32(b->data() + f + format::kFtrSectionCount);
  if (dir <= f && 32ull * n <= f - dir) {
    StoreU64At(b, f + format::kFtrDirectoryChecksum, Xxh64(b->data() + dir, 32ull * n));
  }
  const uint64_t end = LoadU64(b->data() + f + format::kFtrContentEnd);
  if (end <= b->size()) StoreU64At(b, f + format::kFtrContentHash, Xxh64(b->data(), end));
  StoreU64At(b, f + format::kFtrChecksum, Xxh64(b->data() + f, format::kFtrChecksum));
}

// Offset of pair k's record inside META (absolute file offset).
inline size_t PairRecordAt(const std::string& b, uint32_t k) {
  const std::vector<RawSection> sections = RawSections(b);
  const RawSection* meta = FindSection(sections, format::kSecMeta, format::kGlobalSection);
  const uint32_t robots = LoadU32(b.data() + meta->offset);
  return meta->offset + format::kMetaFixedSize + format::kRobotRecordSize * robots +
         format::kPairRecordSize * k;
}

}  // namespace ctab::testing

#endif  // CTAB_TESTS_RUNTIME_TABLE_BYTES_H_
