// The constants of the table file format, shared by the writer
// (common/format/table_writer.cc) and the reader (runtime/src/table_reader.cc).
// schemas/table_format.md is normative; this header mirrors it. Any change
// here bumps kFormatVersion, updates the document and adds a golden file.
#ifndef CTAB_COMMON_FORMAT_TABLE_FORMAT_H_
#define CTAB_COMMON_FORMAT_TABLE_FORMAT_H_

#include <bit>
#include <cstdint>

namespace ctab::format {

// "CTAB" "TBL" 0x1a: the 0x1a (Ctrl-Z) stops `type` on DOS-like systems and
// makes a text-mode transfer visibly break the magic. Read as a LE uint64.
inline constexpr uint64_t kHeaderMagic = 0x1a4c4254'42415443ull;  // bytes "CTABTBL\x1a"
// Different from the header magic so a file cut and glued to another header
// is not mistaken for complete: bytes "ctabEND\n".
inline constexpr uint64_t kFooterMagic = 0x0a444e45'62617463ull;

// The version writers write for three-valued tables; two-valued tables are
// still written as version 2, so their bytes did not change. Readers read
// kMinReadVersion..kFormatVersion: version 1 is version 2 without row-coded
// slices, version 3 is version 2 plus THREE_VALUED (MODEL, BOUNDARY_CELLS)
// (schemas/table_format.md).
inline constexpr uint32_t kFormatVersion = 3;
inline constexpr uint32_t kTwoValuedVersion = 2;
inline constexpr uint32_t kMinReadVersion = 1;

// Every section starts at a multiple of 64 bytes: one cache line, and a
// multiple of every element size, so arrays are read in place after mmap.
inline constexpr uint64_t kAlignment = 64;

inline constexpr uint64_t kHeaderSize = 64;
inline constexpr uint64_t kFooterSize = 64;
inline constexpr uint64_t kDirectoryEntrySize = 32;
inline constexpr uint64_t kMetaFixedSize = 48;
inline constexpr uint64_t kRobotRecordSize = 56;
inline constexpr uint64_t kPairRecordSize = 96;
inline constexpr uint64_t kBuildInfoSize = 64;

// Header field offsets (the first 12 bytes never change between versions).
inline constexpr int kHdrMagic = 0;              // u64
inline constexpr int kHdrVersion = 8;            // u32
inline constexpr int kHdrHeaderSize = 12;        // u32 = 64
inline constexpr int kHdrRequiredFeatures = 16;  // u64
inline constexpr int kHdrOptionalFeatures = 24;  // u64
inline constexpr int kHdrChecksum = 56;          // u64 XXH64 of bytes [0, 56)

// Footer field offsets (relative to file_size - 64).
inline constexpr int kFtrDirectoryOffset = 0;  // u64
inline constexpr int kFtrSectionCount = 8;     // u32 (+ u32 zero)
inline constexpr int kFtrDirectoryChecksum = 16;
inline constexpr int kFtrContentEnd = 24;      // u64: end of the hashed content
inline constexpr int kFtrContentHash = 32;     // u64 XXH64 of bytes [0, content_end)
inline constexpr int kFtrFileSize = 40;        // u64
inline constexpr int kFtrChecksum = 48;        // u64 XXH64 of footer bytes [0, 48)
inline constexpr int kFtrMagic = 56;           // u64 kFooterMagic

// Required features: a reader refuses a file with a bit it does not know.
inline constexpr uint64_t kReqLayout6D = 1ull << 0;     // some pair uses layout 6D
inline constexpr uint64_t kReqLayout5D = 1ull << 1;     // ... 5D (intervals)
inline constexpr uint64_t kReqLayout4D = 1ull << 2;     // ... 4D (slices)
inline constexpr uint64_t kReqSymmetryFold = 1ull << 3;  // some pair is folded in y
// Free / colliding / boundary cells (version 3 only: MODEL and
// BOUNDARY_CELLS sections; a version 1 or 2 file with it is refused as an
// unknown feature, as before).
inline constexpr uint64_t kReqThreeValued = 1ull << 8;
// Reserved (schemas/table_format.md); writers never set it, readers refuse it.
inline constexpr uint64_t kReqRefinedGrid = 1ull << 9;   // multi-resolution refinement
inline constexpr uint64_t kKnownRequiredFeaturesV2 =
    kReqLayout6D | kReqLayout5D | kReqLayout4D | kReqSymmetryFold;
inline constexpr uint64_t kKnownRequiredFeatures = kKnownRequiredFeaturesV2 | kReqThreeValued;
inline constexpr uint64_t KnownRequiredFeatures(uint32_t version) {
  return version >= 3 ? kKnownRequiredFeatures : kKnownRequiredFeaturesV2;
}

// Optional features: a reader may ignore them (and their sections).
inline constexpr uint64_t kOptSignature = 1ull << 0;  // reserved: a publisher signature section
inline constexpr uint64_t kKnownOptionalFeatures = 0;

// Section kinds (directory entry `kind`). Unknown kinds are checksummed and
// otherwise skipped; a kind a reader must understand comes with a required bit.
enum SectionKind : uint32_t {
  kSecMeta = 1,             // global: cell, robots, grid, pairs, strings
  kSecCodes = 2,            // per pair: u64 node codes, strictly increasing
  kSecLevels = 3,           // per pair: u8 node levels
  kSecIntervalOffsets = 4,  // per pair, 5D: u32, node_count + 1 entries
  kSecIntervals = 5,        // per pair, 5D: (first, last) in u8 or u16
  kSecSliceIds = 6,         // per pair, 4D: u8 | u16 | u32 per node
  kSecSlices = 7,           // per pair, 4D: u64 words, slice_count * W
  kSecBuildInfo = 8,        // global, after the hashed content: build time
  kSecSignature = 9,        // reserved (kOptSignature)
  kSecBoundaryCells = 10,   // per pair, version 3: the colliding set's 96-byte pair record
  kSecRowSlices = 11,       // per pair, 4D, version 2: row-coded slices, RowSliceWords u64
  kSecModel = 12,           // global, version 3: the exact model (geometry, tools, mounts)
  kSecCellBounds = 13,      // global, version 3, optional: per-robot-cell body bounds
};

// MODEL section (version 3): fixed part, per-robot part, values.
inline constexpr uint64_t kModelFixedSize = 16;
inline constexpr uint64_t kModelRobotSize = 88;  // + 48 per tool
inline constexpr uint64_t kModelToolSize = 48;
inline constexpr uint32_t kModelDelta3Cell = 1;   // model_kind: docs/cell-model.md
inline constexpr uint32_t kModelRobotDelta3 = 1;  // robot kind: delta3
inline constexpr uint32_t kModelPairsAuto = 1u << 0;  // flags bit 0
inline constexpr uint32_t kMaxModelTools = 8;

// CELL_BOUNDS section (version 3, optional): fixed part, then per robot
// cells x bodies x kCellBoundsBoxSize bytes.
inline constexpr uint64_t kCellBoundsFixedSize = 64;
inline constexpr uint32_t kCellBoundsWorldBytes = 1;  // bounds_kind: world AABBs on a byte grid
inline constexpr uint64_t kCellBoundsBoxSize = 6;     // lo x, y, z, hi x, y, z (u8)

inline constexpr uint32_t kGlobalSection = 0xFFFFFFFFu;  // directory `pair` of global sections

// Pair record flag bits.
inline constexpr uint8_t kPairFolded = 1u << 0;

// Pairs per table: the C API reports colliding pairs in one uint64 mask.
inline constexpr uint32_t kMaxPairs = 64;
// Robots per table: every pair of 11 robots is 55 <= 64 pairs; more robots
// are allowed as long as the pair list stays within kMaxPairs.
inline constexpr uint32_t kMaxRobots = 64;
// Node count limit: the reader's search directory stores u32 node indices.
inline constexpr uint64_t kMaxNodes = 0xFFFFFFFEull;

// Element widths chosen by the writer (narrowest that fits).
inline constexpr int IntervalWidthFor(uint32_t split_cells) { return split_cells <= 256 ? 1 : 2; }
inline constexpr int SliceIdWidthFor(uint64_t slice_count) {
  return slice_count <= 256 ? 1 : slice_count <= 65536 ? 2 : 4;
}
// Words per 4D slice: ceil(rows * cols / 64).
inline constexpr uint64_t SliceWords(uint32_t rows, uint32_t cols) {
  return (uint64_t{rows} * cols + 63) / 64;
}

// Version 2 row-coded slices (schemas/table_format.md "the row-coded slice
// store"): one field of 2w bits per row, lo in bits [0, w), hi in [w, 2w).
// w = bit_width(cols - 1), at least 1 so the empty code (lo 1, hi 0) fits
// when cols = 1. cols <= 1024, so w <= 10 and a field is at most 20 bits.
inline constexpr int RowEndBits(uint32_t cols) {
  const int w = static_cast<int>(std::bit_width(cols - 1u));
  return w < 1 ? 1 : w;
}
inline constexpr int RowFieldBits(uint32_t cols) { return 2 * RowEndBits(cols); }
inline constexpr uint32_t kRowEmptyLo = 1;  // the one empty-row code: lo = 1, hi = 0
inline constexpr uint32_t kRowEmptyHi = 0;
// Field value of row [lo, hi] (or the empty code).
inline constexpr uint64_t RowField(uint32_t lo, uint32_t hi, uint32_t cols) {
  return uint64_t{lo} | (uint64_t{hi} << RowEndBits(cols));
}
// ceil(count * rows * F / 64) + 1 u64 words: the last one a zero guard so an
// 8-byte load at the byte of any field's first bit stays in the section.
inline constexpr uint64_t RowSliceWords(uint64_t count, uint32_t rows, uint32_t cols) {
  return (count * rows * static_cast<uint64_t>(RowFieldBits(cols)) + 63) / 64 + 1;
}

// Bits [pos, pos + n) of the LSB-first bit array `words`, n in 1..64, as
// the low n bits of the result. Reads words[pos / 64] and, only if the bits
// straddle it, the next word.
inline uint64_t BitsAt(const uint64_t* words, uint64_t pos, uint32_t n) {
  const uint64_t w = pos / 64;
  const uint32_t s = static_cast<uint32_t>(pos % 64);
  uint64_t v = words[w] >> s;
  if (s + n > 64) v |= words[w + 1] << (64 - s);  // s > 0 here: no shift by 64
  return n == 64 ? v : v & ((uint64_t{1} << n) - 1);
}

// The canonical kind choice: true iff every row of the bitmap slice `words`
// (rows x cols bits, bit r * cols + c, LSB first) is empty or one run of
// set bits. Writes each row's (lo, hi) or the empty code to lo[r], hi[r]
// when those are not null (they then need rows entries); on false, the
// rows before the first row that is not one run are written.
// A row is one run iff its set bits fill [first, last]: popcount equals
// last - first + 1. Whole 64-bit chunks at a time (ctz, clz, popcount):
// the writer calls this twice per slice of every 4D table, and the bit by
// bit loop it replaces was most of a two_delta_fine table write (0.28 s).
inline bool SliceRowsAreIntervals(const uint64_t* words, uint32_t rows, uint32_t cols,
                                  uint32_t* lo = nullptr, uint32_t* hi = nullptr) {
  for (uint32_t r = 0; r < rows; ++r) {
    const uint64_t base = uint64_t{r} * cols;
    uint32_t first = 0, last = 0, count = 0;
    for (uint32_t c = 0; c < cols; c += 64) {
      const uint32_t n = cols - c < 64 ? cols - c : 64;
      const uint64_t v = BitsAt(words, base + c, n);
      if (v == 0) continue;
      if (count == 0) first = c + static_cast<uint32_t>(std::countr_zero(v));
      last = c + 63 - static_cast<uint32_t>(std::countl_zero(v));
      count += static_cast<uint32_t>(std::popcount(v));
    }
    if (count != 0 && count != last - first + 1) return false;
    if (lo != nullptr) lo[r] = count == 0 ? kRowEmptyLo : first;
    if (hi != nullptr) hi[r] = count == 0 ? kRowEmptyHi : last;
  }
  return true;
}

}  // namespace ctab::format

#endif  // CTAB_COMMON_FORMAT_TABLE_FORMAT_H_
