// Decodes and verifies what common/format/table_writer.cc writes
// (schemas/table_format.md, versions 1 to 3). Every check happens here, once, in
// the order of the format document's "What the reader checks"; the query
// path then reads the arrays in place without checking anything.
//
// Bounds arithmetic: every offset and size comes from the file, so sums are
// checked for overflow before use (Within()).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>

#include "common/le_coding.h"
#include "common/xxhash64.h"
#include "ctab/ctab.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_directory.h"
#include "runtime/src/model_reader.h"
#include "runtime/src/table_view.h"

namespace ctab::rt {
namespace {

namespace fmt = ::ctab::format;

static_assert(kHostIsLittleEndian,
              "the runtime reads u64/u32 arrays in place: little-endian hosts only");

// True if [off, off + len) lies within [0, limit), without overflow.
bool Within(uint64_t off, uint64_t len, uint64_t limit) {
  return off <= limit && len <= limit - off;
}

const char* KindName(uint32_t kind) {
  switch (kind) {
    case fmt::kSecMeta: return "META";
    case fmt::kSecCodes: return "CODES";
    case fmt::kSecLevels: return "LEVELS";
    case fmt::kSecIntervalOffsets: return "INTERVAL_OFFSETS";
    case fmt::kSecIntervals: return "INTERVALS";
    case fmt::kSecSliceIds: return "SLICE_IDS";
    case fmt::kSecSlices: return "SLICES";
    case fmt::kSecBuildInfo: return "BUILD_INFO";
    case fmt::kSecRowSlices: return "ROW_SLICES";
    case fmt::kSecBoundaryCells: return "BOUNDARY_CELLS";
    case fmt::kSecModel: return "MODEL";
    case fmt::kSecCellBounds: return "CELL_BOUNDS";
    default: return "unknown";
  }
}

class Parser {
 public:
  Parser(const uint8_t* data, uint64_t size, TableView* out, std::string* detail,
         uint64_t bitmap_budget_bytes)
      : d_(data), size_(size), t_(out), detail_(detail), bitmap_budget_(bitmap_budget_bytes) {}

  int Run() {
    int rc;
    if ((rc = Header()) != 0) return rc;
    if ((rc = Footer()) != 0) return rc;
    if ((rc = Directory()) != 0) return rc;
    if ((rc = Meta()) != 0) return rc;
    if ((rc = ThreeValued()) != 0) return rc;
    for (size_t k = 0; k < t_->pairs.size(); ++k) {
      if ((rc = PairSections(k)) != 0) return rc;
      if ((rc = PairContent(k)) != 0) return rc;
      BuildSpread(&t_->pairs[k]);
      // The plain search's probe count (FindNode), for every pair: a pair
      // with a bitmap has no directory to set it.
      t_->pairs[k].full_steps = std::bit_width(uint64_t{t_->pairs[k].n});
    }
    // After every pair is verified: the bitmaps and the directories trust
    // sorted, disjoint codes and in-range slice ids. The directories only
    // for the pairs left without a bitmap (over budget, memory short, no
    // nodes): a pair with one never reads its directory.
    SplitColliding();
    BuildBitmaps(t_, bitmap_budget_);
    BuildDirectories(t_);
    BuildCollidingLookups();
    if (t_->axes.size() == 6) {
      for (int i = 0; i < 6; ++i) {
        t_->packed.min[i] = t_->axes[i].min;
        t_->packed.max[i] = t_->axes[i].max;
        t_->packed.scale[i] = t_->axes[i].scale;
        t_->packed.last[i] = static_cast<int32_t>(t_->axes[i].cells) - 1;
      }
    }
    return 0;
  }

 private:
  int Fail(int code, std::string msg) {
    *detail_ = std::move(msg);
    return code;
  }

  int Header() {
    if (size_ < fmt::kHeaderSize + fmt::kFooterSize + fmt::kAlignment) {
      return Fail(CTAB_E_FORMAT, "file too small for a ctab table (" + std::to_string(size_) +
                                     " bytes; truncated?)");
    }
    if (LoadU64(d_ + fmt::kHdrMagic) != fmt::kHeaderMagic) {
      return Fail(CTAB_E_FORMAT, "bad header magic: not a ctab table");
    }
    t_->format_version = LoadU32(d_ + fmt::kHdrVersion);
    if (t_->format_version < fmt::kMinReadVersion || t_->format_version > fmt::kFormatVersion) {
      return Fail(CTAB_E_VERSION, "format version " + std::to_string(t_->format_version) +
                                      " not supported (this runtime reads versions " +
                                      std::to_string(fmt::kMinReadVersion) + " to " +
                                      std::to_string(fmt::kFormatVersion) + ")");
    }
    if (LoadU64(d_ + fmt::kHdrChecksum) != Xxh64(d_, fmt::kHdrChecksum)) {
      return Fail(CTAB_E_CHECKSUM, "header checksum mismatch");
    }
    if (LoadU32(d_ + fmt::kHdrHeaderSize) != fmt::kHeaderSize) {
      return Fail(CTAB_E_CORRUPT, "header: header_size is not 64");
    }
    t_->required_features = LoadU64(d_ + fmt::kHdrRequiredFeatures);
    t_->optional_features = LoadU64(d_ + fmt::kHdrOptionalFeatures);
    const uint64_t unknown = t_->required_features & ~fmt::KnownRequiredFeatures(t_->format_version);
    if (unknown != 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "0x%llx", static_cast<unsigned long long>(unknown));
      return Fail(CTAB_E_FEATURE,
                  std::string("table requires unknown features (required bits ") + buf + ")");
    }
    for (int i = 32; i < 56; ++i) {
      if (d_[i] != 0) return Fail(CTAB_E_CORRUPT, "header: reserved bytes not zero");
    }
    return 0;
  }

  int Footer() {
    const uint8_t* f = d_ + size_ - fmt::kFooterSize;
    if (LoadU64(f + fmt::kFtrMagic) != fmt::kFooterMagic) {
      return Fail(CTAB_E_FORMAT, "bad footer magic: file truncated or extended");
    }
    if (LoadU64(f + fmt::kFtrChecksum) != Xxh64(f, fmt::kFtrChecksum)) {
      return Fail(CTAB_E_CHECKSUM, "footer checksum mismatch");
    }
    if (LoadU64(f + fmt::kFtrFileSize) != size_) {
      return Fail(CTAB_E_FORMAT, "footer says the file has " +
                                     std::to_string(LoadU64(f + fmt::kFtrFileSize)) +
                                     " bytes, it has " + std::to_string(size_) +
                                     " (truncated or extended)");
    }
    t_->file_size = size_;
    dir_offset_ = LoadU64(f + fmt::kFtrDirectoryOffset);
    section_count_ = LoadU32(f + fmt::kFtrSectionCount);
    content_end_ = LoadU64(f + fmt::kFtrContentEnd);
    t_->content_hash = LoadU64(f + fmt::kFtrContentHash);
    if (LoadU32(f + fmt::kFtrSectionCount + 4) != 0) {
      return Fail(CTAB_E_CORRUPT, "footer: reserved word not zero");
    }
    return 0;
  }

  int Directory() {
    const uint64_t limit = size_ - fmt::kFooterSize;
    if (dir_offset_ % fmt::kAlignment != 0 || dir_offset_ < fmt::kHeaderSize ||
        !Within(dir_offset_, uint64_t{section_count_} * fmt::kDirectoryEntrySize, limit)) {
      return Fail(CTAB_E_CORRUPT, "footer: directory offset/size out of bounds");
    }
    const uint64_t dir_bytes = uint64_t{section_count_} * fmt::kDirectoryEntrySize;
    if (LoadU64(d_ + size_ - fmt::kFooterSize + fmt::kFtrDirectoryChecksum) !=
        Xxh64(d_ + dir_offset_, dir_bytes)) {
      return Fail(CTAB_E_CHECKSUM, "directory checksum mismatch");
    }
    for (uint64_t i = dir_offset_ + dir_bytes; i < limit; ++i) {
      if (d_[i] != 0) return Fail(CTAB_E_CORRUPT, "directory padding not zero");
    }
    uint64_t prev_end = fmt::kHeaderSize;
    for (uint32_t i = 0; i < section_count_; ++i) {
      const uint8_t* e = d_ + dir_offset_ + uint64_t{i} * fmt::kDirectoryEntrySize;
      SectionInfo s{LoadU32(e), LoadU32(e + 4), LoadU64(e + 8), LoadU64(e + 16), LoadU64(e + 24)};
      const std::string name = "section " + std::to_string(i) + " (" + KindName(s.kind) + ")";
      if (s.offset % fmt::kAlignment != 0) return Fail(CTAB_E_CORRUPT, name + ": misaligned");
      if (s.offset < prev_end || !Within(s.offset, s.size, dir_offset_)) {
        return Fail(CTAB_E_CORRUPT, name + ": offset/size out of bounds or overlapping");
      }
      for (uint64_t j = prev_end; j < s.offset; ++j) {
        if (d_[j] != 0) return Fail(CTAB_E_CORRUPT, name + ": padding before it not zero");
      }
      prev_end = s.offset + s.size;
      t_->sections.push_back(s);
    }
    for (uint64_t j = prev_end; j < dir_offset_; ++j) {
      if (d_[j] != 0) return Fail(CTAB_E_CORRUPT, "padding before the directory not zero");
    }
    for (size_t i = 0; i < t_->sections.size(); ++i) {
      const SectionInfo& s = t_->sections[i];
      if (Xxh64(d_ + s.offset, s.size) != s.checksum) {
        return Fail(CTAB_E_CHECKSUM, "section " + std::to_string(i) + " (" + KindName(s.kind) +
                                         (s.pair == fmt::kGlobalSection
                                              ? std::string()
                                              : ", pair " + std::to_string(s.pair)) +
                                         ") checksum mismatch");
      }
    }
    // Exactly one META and one BUILD_INFO; BUILD_INFO starts the unhashed tail.
    const SectionInfo* meta = nullptr;
    const SectionInfo* info = nullptr;
    for (const SectionInfo& s : t_->sections) {
      const SectionInfo** slot =
          s.kind == fmt::kSecMeta ? &meta : s.kind == fmt::kSecBuildInfo ? &info : nullptr;
      if (slot == nullptr) continue;
      if (*slot != nullptr) return Fail(CTAB_E_CORRUPT, std::string("duplicate ") + KindName(s.kind));
      if (s.pair != fmt::kGlobalSection) {
        return Fail(CTAB_E_CORRUPT, std::string(KindName(s.kind)) + " must be a global section");
      }
      *slot = &s;
    }
    if (meta == nullptr) return Fail(CTAB_E_CORRUPT, "no META section");
    if (info == nullptr) return Fail(CTAB_E_CORRUPT, "no BUILD_INFO section");
    if (info->offset != content_end_ || info->size != fmt::kBuildInfoSize) {
      return Fail(CTAB_E_CORRUPT, "BUILD_INFO is not at content_end or has the wrong size");
    }
    for (const SectionInfo& s : t_->sections) {
      if (s.kind != fmt::kSecBuildInfo && s.offset < content_end_ &&
          s.offset + s.size > content_end_) {
        return Fail(CTAB_E_CORRUPT, "a section straddles content_end");
      }
      // An empty section may start at content_end (the CODES, LEVELS or
      // INTERVALS of a pair with no colliding cell, when nothing follows
      // them): it holds no byte, so nothing unhashed is read.
      const bool outside = s.offset > content_end_ || (s.offset == content_end_ && s.size > 0);
      if (outside && (s.kind == fmt::kSecMeta || IsPairKind(s.kind) ||
                      (t_->format_version >= 3 &&
                       (s.kind == fmt::kSecModel || s.kind == fmt::kSecBoundaryCells ||
                        s.kind == fmt::kSecCellBounds)))) {
        return Fail(CTAB_E_CORRUPT, std::string(KindName(s.kind)) + " lies outside the hashed content");
      }
    }
    if (Xxh64(d_, content_end_) != t_->content_hash) {
      return Fail(CTAB_E_CHECKSUM, "content hash mismatch");
    }
    t_->build_time_unix = LoadI64(d_ + info->offset);
    for (uint64_t j = 8; j < info->size; ++j) {
      if (d_[info->offset + j] != 0) return Fail(CTAB_E_CORRUPT, "BUILD_INFO reserved bytes not zero");
    }
    meta_ = *meta;
    return 0;
  }

  int String(const uint8_t* rec, std::string* out, const std::string& what) {
    const uint32_t off = LoadU32(rec), len = LoadU32(rec + 4);
    if (off < strings_begin_ || !Within(off, len, meta_.size)) {
      return Fail(CTAB_E_CORRUPT, "META: " + what + " string out of bounds");
    }
    out->assign(reinterpret_cast<const char*>(d_ + meta_.offset + off), len);
    return 0;
  }

  // Names are what a server pins and the C API hands out as C strings:
  // not empty, no NUL inside (which would cut them short).
  int Name(const std::string& name, const std::string& what) {
    if (name.empty()) return Fail(CTAB_E_CORRUPT, "META: " + what + " is empty");
    if (name.find('\0') != std::string::npos) {
      return Fail(CTAB_E_CORRUPT, "META: " + what + " holds a NUL byte");
    }
    return 0;
  }

  int Meta() {
    const uint8_t* m = d_ + meta_.offset;
    if (meta_.size < fmt::kMetaFixedSize) return Fail(CTAB_E_CORRUPT, "META too small");
    const uint32_t robots = LoadU32(m), pairs = LoadU32(m + 4);
    if (robots < 2 || robots > fmt::kMaxRobots) {
      return Fail(CTAB_E_CORRUPT, "META: robot count " + std::to_string(robots) + " not in 2..64");
    }
    if (pairs > fmt::kMaxPairs) {
      return Fail(CTAB_E_FEATURE, "META: " + std::to_string(pairs) +
                                      " pairs; the C API reports at most 64");
    }
    if (pairs == 0) return Fail(CTAB_E_CORRUPT, "META: no pairs");
    strings_begin_ = fmt::kMetaFixedSize + fmt::kRobotRecordSize * robots +
                     fmt::kPairRecordSize * pairs;
    if (strings_begin_ > meta_.size) return Fail(CTAB_E_CORRUPT, "META: records exceed the section");
    for (int i = 0; i < 3; ++i) {
      const uint32_t g = LoadU32(m + 8 + 4 * i);
      if (g < 2 || g > 1024 || (g & (g - 1)) != 0) {
        return Fail(CTAB_E_CORRUPT, "META: grid[" + std::to_string(i) + "] = " + std::to_string(g) +
                                        " is not a power of two in 2..1024");
      }
      t_->grid[i] = g;
    }
    t_->threshold = LoadU32(m + 20);
    t_->config_hash = LoadU64(m + 24);
    int rc;
    if ((rc = String(m + 32, &t_->cell, "cell name")) != 0) return rc;
    if ((rc = Name(t_->cell, "cell name")) != 0) return rc;
    if ((rc = String(m + 40, &t_->builder_version, "builder version")) != 0) return rc;
    for (uint32_t r = 0; r < robots; ++r) {
      const uint8_t* rec = m + fmt::kMetaFixedSize + fmt::kRobotRecordSize * r;
      RobotView rv;
      for (int i = 0; i < 3; ++i) {
        rv.workspace_min[i] = LoadF64(rec + 8 * i);
        rv.workspace_max[i] = LoadF64(rec + 24 + 8 * i);
        // Every query path maps with these numbers: a grid whose mapping
        // is not exact would read outside the pair's arrays or answer from
        // the wrong cell (common/grid.h AxisGridFlaw).
        if (const char* flaw =
                AxisGridFlaw(rv.workspace_min[i], rv.workspace_max[i], t_->grid[i])) {
          return Fail(CTAB_E_CORRUPT, "META: robot " + std::to_string(r) + " workspace axis " +
                                          "xyz"[i] + " invalid: " + flaw);
        }
        rv.axis[i] = AxisGrid(rv.workspace_min[i], rv.workspace_max[i], t_->grid[i]);
      }
      if ((rc = String(rec + 48, &rv.name, "robot name")) != 0) return rc;
      if ((rc = Name(rv.name, "robot " + std::to_string(r) + " name")) != 0) return rc;
      for (uint32_t q = 0; q < r; ++q) {
        if (t_->robots[q].name == rv.name) {
          return Fail(CTAB_E_CORRUPT, "META: robots " + std::to_string(q) + " and " +
                                          std::to_string(r) + " have the same name");
        }
      }
      for (int i = 0; i < 3; ++i) t_->axes.push_back(rv.axis[i]);
      t_->robots.push_back(std::move(rv));
    }
    uint64_t needed = 0;
    for (uint32_t k = 0; k < pairs; ++k) {
      const uint8_t* rec = m + fmt::kMetaFixedSize + fmt::kRobotRecordSize * robots +
                           fmt::kPairRecordSize * k;
      if ((rc = PairRecord(k, rec, &needed)) != 0) return rc;
      for (uint32_t q = 0; q < k; ++q) {
        if (t_->pairs[q].robot_a == t_->pairs[k].robot_a &&
            t_->pairs[q].robot_b == t_->pairs[k].robot_b) {
          return Fail(CTAB_E_CORRUPT, "META: pairs " + std::to_string(q) + " and " +
                                          std::to_string(k) + " are the same robots");
        }
      }
    }
    if (needed != (t_->required_features & ~fmt::kReqThreeValued)) {
      return Fail(CTAB_E_CORRUPT, "required feature bits do not match the pairs' layouts and folds");
    }
    return 0;
  }

  int PairRecord(uint32_t k, const uint8_t* rec, uint64_t* needed) {
    const std::string where = "META: pair " + std::to_string(k) + ": ";
    PairView p;
    p.robot_a = LoadU32(rec);
    p.robot_b = LoadU32(rec + 4);
    if (p.robot_a >= p.robot_b || p.robot_b >= t_->robots.size()) {
      return Fail(CTAB_E_CORRUPT, where + "robot indices out of range or unordered");
    }
    p.dims = rec[8];
    const uint8_t s0 = rec[9], s1 = rec[10], flags = rec[11];
    if (p.dims != 4 && p.dims != 5 && p.dims != 6) {
      return Fail(CTAB_E_CORRUPT, where + "layout " + std::to_string(p.dims) + " unknown");
    }
    // Version 2 gives bytes 88..96 to row_slice_count (4D); version 1 keeps them zero.
    const uint64_t nr = LoadU64(rec + 88);
    if ((flags & ~fmt::kPairFolded) != 0 || LoadU16(rec + 14) != 0 ||
        (t_->format_version == 1 && nr != 0)) {
      return Fail(CTAB_E_CORRUPT, where + "reserved bits not zero");
    }
    p.folded = (flags & fmt::kPairFolded) != 0;
    *needed |= p.dims == 6 ? fmt::kReqLayout6D : p.dims == 5 ? fmt::kReqLayout5D : fmt::kReqLayout4D;
    if (p.folded) *needed |= fmt::kReqSymmetryFold;
    const bool s0_used = p.dims <= 5, s1_used = p.dims == 4;
    if ((s0_used ? s0 > 5 : s0 != 0xFF) || (s1_used ? (s1 > 5 || s1 == s0) : s1 != 0xFF)) {
      return Fail(CTAB_E_CORRUPT, where + "split axes invalid for the layout");
    }
    p.split0 = s0_used ? s0 : -1;
    p.split1 = s1_used ? s1 : -1;
    p.grid_y = t_->grid[1];
    for (int j = 0; j < 6; ++j) {
      p.axis_cells[j] = LoadU32(rec + 16 + 4 * j);
      uint32_t expect = t_->grid[j % 3];
      if (j == 1 && p.folded) expect /= 2;
      if (p.axis_cells[j] != expect) {
        return Fail(CTAB_E_CORRUPT, where + "axis_cells[" + std::to_string(j) + "] = " +
                                        std::to_string(p.axis_cells[j]) + ", expected " +
                                        std::to_string(expect) + " from grid and fold");
      }
    }
    std::array<int, kMaxMortonAxes> bits{};
    int key = 0;
    for (int j = 0; j < 6; ++j) {
      if (j == p.split0 || j == p.split1) continue;
      p.key_axes[key] = j;
      bits[key] = Log2Exact(p.axis_cells[j]);
      ++key;
    }
    p.space = MortonSpace(key, bits);
    for (int l = 0; l <= p.space.max_level(); ++l) {
      const int s = p.space.span_bits(l);
      p.span_mask[l] = s >= 64 ? ~uint64_t{0} : (uint64_t{1} << s) - 1;
    }
    const int iw = rec[12], sw = rec[13];
    const uint32_t rows = LoadU32(rec + 40), cols = LoadU32(rec + 44);
    const uint64_t n = LoadU64(rec + 48);
    const uint64_t ni = LoadU64(rec + 56), ns = LoadU64(rec + 64);
    if (n > fmt::kMaxNodes) return Fail(CTAB_E_FEATURE, where + "more nodes than this runtime indexes");
    p.n = static_cast<uint32_t>(n);
    p.colliding_cells = LoadU64(rec + 72);
    p.cells_added_by_clustering = LoadU64(rec + 80);
    if (p.dims == 5) {
      if (iw != fmt::IntervalWidthFor(p.axis_cells[p.split0])) {
        return Fail(CTAB_E_CORRUPT, where + "interval width is not the narrowest that fits");
      }
      p.interval_width = iw;
      p.interval_count = ni;
    } else if (iw != 0 || ni != 0) {
      return Fail(CTAB_E_CORRUPT, where + "interval fields set for a non-5D layout");
    }
    if (p.dims == 4) {
      if (rows != p.axis_cells[p.split0] || cols != p.axis_cells[p.split1]) {
        return Fail(CTAB_E_CORRUPT, where + "slice shape does not match the split axes");
      }
      if (sw != fmt::SliceIdWidthFor(ns)) {
        return Fail(CTAB_E_CORRUPT, where + "slice id width is not the narrowest that fits");
      }
      if (n > 0 && ns == 0) return Fail(CTAB_E_CORRUPT, where + "nodes but no slices");
      if (nr > ns) {
        return Fail(CTAB_E_CORRUPT, where + "row_slice_count " + std::to_string(nr) +
                                        " exceeds slice_count " + std::to_string(ns));
      }
      p.slice_rows = rows;
      p.slice_cols = cols;
      p.slice_id_width = sw;
      p.slice_count = ns;
      p.row_slice_count = nr;
      p.words_per_slice = fmt::SliceWords(rows, cols);
      p.row_end_bits = fmt::RowEndBits(cols);
      p.row_field_bits = fmt::RowFieldBits(cols);
      p.row_end_mask = (uint32_t{1} << p.row_end_bits) - 1;
    } else if (sw != 0 || ns != 0 || rows != 0 || cols != 0 || nr != 0) {
      return Fail(CTAB_E_CORRUPT, where + "slice fields set for a non-4D layout");
    }
    t_->pairs.push_back(std::move(p));
    return 0;
  }

  // Finds the pair's sections, checks presence, uniqueness and exact sizes.
  int PairSections(size_t k) {
    PairView& p = t_->pairs[k];
    const std::string where = "pair " + std::to_string(k) + ": ";
    const SectionInfo* found[fmt::kSecRowSlices + 1] = {};
    for (const SectionInfo& s : t_->sections) {
      if (!IsPairKind(s.kind)) continue;  // global, or unknown: skipped
      if (s.pair >= t_->pairs.size()) {
        return Fail(CTAB_E_CORRUPT, std::string(KindName(s.kind)) + " section for pair " +
                                        std::to_string(s.pair) + ", which does not exist");
      }
      if (s.pair != k) continue;
      if (found[s.kind] != nullptr) {
        return Fail(CTAB_E_CORRUPT, where + "duplicate " + KindName(s.kind) + " section");
      }
      found[s.kind] = &s;
    }
    struct Need {
      uint32_t kind;
      bool used;
      uint64_t size;
    };
    // Counted sizes may wrap for lying counts; the wrap is caught below
    // (count > section bytes), as the sizes were checked to fit the file.
    const uint64_t bitmap_count = p.slice_count - p.row_slice_count;
    const uint64_t row_unit = uint64_t{p.slice_rows} * static_cast<uint64_t>(p.row_field_bits);
    const bool row_fits = row_unit == 0 || p.row_slice_count <= (~uint64_t{0} - 63) / row_unit;
    const uint64_t row_words =
        row_fits ? fmt::RowSliceWords(p.row_slice_count, p.slice_rows, p.slice_cols) : 0;
    const bool v2 = t_->format_version >= 2;
    const Need needs[] = {
        {fmt::kSecCodes, true, uint64_t{p.n} * 8},
        {fmt::kSecLevels, true, p.n},
        {fmt::kSecIntervalOffsets, p.dims == 5, (uint64_t{p.n} + 1) * 4},
        {fmt::kSecIntervals, p.dims == 5, p.interval_count * 2 * p.interval_width},
        {fmt::kSecSliceIds, p.dims == 4, uint64_t{p.n} * p.slice_id_width},
        {fmt::kSecSlices, p.dims == 4, bitmap_count * p.words_per_slice * 8},
        {fmt::kSecRowSlices, p.dims == 4 && v2, row_words * 8},
    };
    for (const Need& nd : needs) {
      const SectionInfo* s = found[nd.kind];
      if (!nd.used) {
        if (s != nullptr) return Fail(CTAB_E_CORRUPT, where + KindName(nd.kind) + " section not used by its layout");
        continue;
      }
      if (s == nullptr) return Fail(CTAB_E_CORRUPT, where + "missing " + KindName(nd.kind) + " section");
      // The size fields were checked to fit the file, so a counted size that
      // would not fit (or overflowed) differs from s->size here.
      if (s->size != nd.size || (nd.kind == fmt::kSecIntervals && p.interval_count > s->size) ||
          (nd.kind == fmt::kSecSlices && bitmap_count > s->size) ||
          (nd.kind == fmt::kSecRowSlices && (!row_fits || row_words > s->size))) {
        return Fail(CTAB_E_CORRUPT, where + KindName(nd.kind) + " has " + std::to_string(s->size) +
                                        " bytes, the pair record implies " + std::to_string(nd.size));
      }
      const uint8_t* base = d_ + s->offset;
      switch (nd.kind) {
        case fmt::kSecCodes: p.codes = reinterpret_cast<const uint64_t*>(base); break;
        case fmt::kSecLevels: p.levels = base; break;
        case fmt::kSecIntervalOffsets: p.interval_offsets = reinterpret_cast<const uint32_t*>(base); break;
        case fmt::kSecIntervals: p.intervals = base; break;
        case fmt::kSecSliceIds: p.slice_ids = base; break;
        case fmt::kSecSlices: p.slices = reinterpret_cast<const uint64_t*>(base); break;
        case fmt::kSecRowSlices: p.row_slices = base; break;
      }
    }
    return 0;
  }

  int PairContent(size_t k) {
    PairView& p = t_->pairs[k];
    const std::string where = "pair " + std::to_string(k) + ": ";
    const int total = p.space.total_bits();
    const uint64_t key_end_minus_1 = total >= 64 ? ~uint64_t{0} : (uint64_t{1} << total) - 1;
    uint64_t prev_last = 0;  // last code covered by the previous node
    for (uint32_t i = 0; i < p.n; ++i) {
      const uint8_t level = p.levels[i];
      if (level > p.space.max_level()) {
        return Fail(CTAB_E_CORRUPT, where + "node " + std::to_string(i) + " level " +
                                        std::to_string(level) + " exceeds the key space's " +
                                        std::to_string(p.space.max_level()));
      }
      const uint64_t code = p.codes[i], mask = p.span_mask[level];
      if ((code & mask) != 0 || code > key_end_minus_1) {
        return Fail(CTAB_E_CORRUPT, where + "node " + std::to_string(i) +
                                        " code not aligned to its level or outside the key space");
      }
      if (i > 0 && code <= prev_last) {
        return Fail(CTAB_E_CORRUPT, where + "codes not strictly sorted and disjoint at node " +
                                        std::to_string(i));
      }
      prev_last = code | mask;
    }
    if (p.dims == 5) {
      if (p.interval_offsets[0] != 0 || p.interval_offsets[p.n] != p.interval_count) {
        return Fail(CTAB_E_CORRUPT, where + "interval offsets do not span the intervals");
      }
      const uint32_t cells = p.axis_cells[p.split0];
      for (uint32_t i = 0; i < p.n; ++i) {
        const uint32_t b = p.interval_offsets[i], e = p.interval_offsets[i + 1];
        if (e < b || e > p.interval_count) {
          return Fail(CTAB_E_CORRUPT,
                      where + "interval offsets not monotone or out of range at node " +
                          std::to_string(i));
        }
        int64_t prev = -1;
        for (uint32_t j = b; j < e; ++j) {
          const uint32_t first = IntervalEnd(p, j, 0), last = IntervalEnd(p, j, 1);
          if (first > last || last >= cells || static_cast<int64_t>(first) <= prev) {
            return Fail(CTAB_E_CORRUPT, where + "interval " + std::to_string(j) +
                                            " out of range, empty or not sorted/disjoint");
          }
          prev = last;
        }
      }
    }
    if (p.dims == 4) {
      for (uint32_t i = 0; i < p.n; ++i) {
        const uint64_t id = SliceId(p, i);
        if (id >= p.slice_count) {
          return Fail(CTAB_E_CORRUPT, where + "node " + std::to_string(i) + " slice id " +
                                          std::to_string(id) + " >= slice count " +
                                          std::to_string(p.slice_count));
        }
      }
      const uint64_t bitmaps = p.slice_count - p.row_slice_count;
      const uint64_t bits = uint64_t{p.slice_rows} * p.slice_cols;
      if (bits % 64 != 0) {
        const uint64_t pad = ~((uint64_t{1} << (bits % 64)) - 1);
        for (uint64_t s = 0; s < bitmaps; ++s) {
          if ((p.slices[(s + 1) * p.words_per_slice - 1] & pad) != 0) {
            return Fail(CTAB_E_CORRUPT, where + "slice " + std::to_string(s + p.row_slice_count) +
                                            " padding bits set");
          }
        }
      }
      if (t_->format_version >= 2) {
        // Canonical kinds: a bitmap slice must have a row that is not one run.
        for (uint64_t s = 0; s < bitmaps; ++s) {
          if (fmt::SliceRowsAreIntervals(p.slices + s * p.words_per_slice, p.slice_rows,
                                         p.slice_cols)) {
            return Fail(CTAB_E_CORRUPT,
                        where + "bitmap slice " + std::to_string(s + p.row_slice_count) +
                            " has only interval rows: it must be row-coded (not canonical)");
          }
        }
        int rc;
        if ((rc = RowFields(p, where)) != 0) return rc;
      }
    }
    return 0;
  }

  // Every row field lo <= hi < cols or exactly the empty code; zero past
  // the last field (guard word included). Reads the stream by aligned words
  // (not by the query's unaligned load) so this check shares no code with it.
  int RowFields(const PairView& p, const std::string& where) {
    const uint64_t fields = p.row_slice_count * p.slice_rows;
    const uint64_t words = fmt::RowSliceWords(p.row_slice_count, p.slice_rows, p.slice_cols);
    const uint64_t* w = reinterpret_cast<const uint64_t*>(p.row_slices);  // 64-byte aligned
    const int wb = p.row_end_bits, fb = p.row_field_bits;
    const uint64_t field_mask = (uint64_t{1} << fb) - 1;
    for (uint64_t f = 0; f < fields; ++f) {
      const uint64_t pos = f * static_cast<uint64_t>(fb), at = pos % 64;
      uint64_t v = w[pos / 64] >> at;
      if (at + static_cast<uint64_t>(fb) > 64) v |= w[pos / 64 + 1] << (64 - at);
      v &= field_mask;
      const uint32_t lo = static_cast<uint32_t>(v & p.row_end_mask);
      const uint32_t hi = static_cast<uint32_t>(v >> wb);
      const bool empty = lo == fmt::kRowEmptyLo && hi == fmt::kRowEmptyHi;
      if (!empty && !(lo <= hi && hi < p.slice_cols)) {
        return Fail(CTAB_E_CORRUPT, where + "row-coded slice " +
                                        std::to_string(f / p.slice_rows) + " row " +
                                        std::to_string(f % p.slice_rows) + ": field (" +
                                        std::to_string(lo) + ", " + std::to_string(hi) +
                                        ") is neither lo <= hi < cols nor the empty code (1, 0)");
      }
    }
    const uint64_t end = fields * static_cast<uint64_t>(fb);  // first bit past the fields
    for (uint64_t i = end / 64; i < words; ++i) {
      const uint64_t keep = i == end / 64 ? end % 64 : 0;  // field bits in this word
      const uint64_t tail = keep == 0 ? w[i] : w[i] >> keep;
      if (tail != 0) {
        return Fail(CTAB_E_CORRUPT, where + "ROW_SLICES bits past the last field not zero");
      }
    }
    return 0;
  }

  // Version 3 (schemas/table_format.md "Version 3: three-valued tables"):
  // THREE_VALUED is set iff the version is 3; then exactly one global MODEL
  // (verified by ParseModelSection) and per pair k exactly one
  // BOUNDARY_CELLS section (a 96-byte pair record for pair k's colliding
  // set, with the same robots, layout, split axes and fold). The colliding
  // sets are appended to t_->pairs as pairs P .. 2P - 1, so that their
  // sections (directory pair index P + k) go through the same checks as
  // every pair's; SplitColliding moves them to t_->colliding afterwards.
  int ThreeValued() {
    const bool three = (t_->required_features & fmt::kReqThreeValued) != 0;
    if (t_->format_version >= 3 && !three) {
      return Fail(CTAB_E_CORRUPT, "version 3 table without the THREE_VALUED feature bit");
    }
    if (!three) return 0;  // kinds 10 and 12 of a version 1 or 2 file are unknown: skipped
    const size_t P = t_->pairs.size();
    const SectionInfo* model = nullptr;
    const SectionInfo* bounds = nullptr;
    std::vector<const SectionInfo*> record(P, nullptr);
    for (const SectionInfo& s : t_->sections) {
      if (s.kind == fmt::kSecModel) {
        if (model != nullptr) return Fail(CTAB_E_CORRUPT, "duplicate MODEL");
        if (s.pair != fmt::kGlobalSection) return Fail(CTAB_E_CORRUPT, "MODEL must be a global section");
        model = &s;
      } else if (s.kind == fmt::kSecCellBounds) {
        if (bounds != nullptr) return Fail(CTAB_E_CORRUPT, "duplicate CELL_BOUNDS");
        if (s.pair != fmt::kGlobalSection) {
          return Fail(CTAB_E_CORRUPT, "CELL_BOUNDS must be a global section");
        }
        bounds = &s;
      } else if (s.kind == fmt::kSecBoundaryCells) {
        if (s.pair >= P) {
          return Fail(CTAB_E_CORRUPT, "BOUNDARY_CELLS section for pair " + std::to_string(s.pair) +
                                          ", which does not exist");
        }
        if (record[s.pair] != nullptr) {
          return Fail(CTAB_E_CORRUPT, "pair " + std::to_string(s.pair) + ": duplicate BOUNDARY_CELLS");
        }
        record[s.pair] = &s;
      }
    }
    if (model == nullptr) return Fail(CTAB_E_CORRUPT, "three-valued table without a MODEL section");
    int rc;
    if ((rc = ParseModelSection(d_ + model->offset, model->size, t_, detail_)) != 0) return rc;
    // Optional: version 3 tables written before it have none.
    if (bounds != nullptr &&
        (rc = ParseCellBoundsSection(d_ + bounds->offset, bounds->size, t_, detail_)) != 0) {
      return rc;
    }
    uint64_t needed = 0;
    for (size_t k = 0; k < P; ++k) {
      const std::string where = "pair " + std::to_string(k) + ": BOUNDARY_CELLS: ";
      if (record[k] == nullptr) return Fail(CTAB_E_CORRUPT, "pair " + std::to_string(k) + ": no BOUNDARY_CELLS");
      if (record[k]->size != fmt::kPairRecordSize) {
        return Fail(CTAB_E_CORRUPT, where + "not one 96-byte pair record");
      }
      if ((rc = PairRecord(static_cast<uint32_t>(P + k), d_ + record[k]->offset, &needed)) != 0) {
        return rc;
      }
      const PairView &p = t_->pairs[k], &q = t_->pairs.back();
      if (q.robot_a != p.robot_a || q.robot_b != p.robot_b || q.dims != p.dims ||
          q.split0 != p.split0 || q.split1 != p.split1 || q.folded != p.folded) {
        return Fail(CTAB_E_CORRUPT, where + "robots, layout, split axes or fold differ from the pair's");
      }
    }
    t_->three_valued = true;
    return 0;
  }

  // Moves the colliding sets (pairs P .. 2P - 1 while verifying) to
  // t_->colliding once every pair's content is verified.
  void SplitColliding() {
    if (!t_->three_valued) return;
    const size_t P = t_->pairs.size() / 2;
    for (size_t k = P; k < 2 * P; ++k) t_->colliding.push_back(std::move(t_->pairs[k]));
    t_->pairs.resize(P);
  }

  // The colliding sets' lookups (a bitmap within their own budget, else a
  // directory), as the pairs get theirs.
  void BuildCollidingLookups() {
    if (!t_->three_valued) return;
    TableView sets;
    sets.pairs = std::move(t_->colliding);
    BuildBitmaps(&sets, bitmap_budget_);
    BuildDirectories(&sets);
    t_->colliding = std::move(sets.pairs);
  }

  // A pair section kind this reader knows (version 1 files: kinds 2..7;
  // ROW_SLICES is unknown there, so skipped as the version 1 rules say).
  bool IsPairKind(uint32_t kind) const {
    if (kind >= fmt::kSecCodes && kind <= fmt::kSecSlices) return true;
    return kind == fmt::kSecRowSlices && t_->format_version >= 2;
  }

  static uint32_t IntervalEnd(const PairView& p, uint64_t j, int which) {
    return p.interval_width == 1 ? p.intervals[2 * j + which]
                                 : LoadU16(p.intervals + 4 * j + 2 * which);
  }
  static uint64_t SliceId(const PairView& p, uint64_t i) {
    switch (p.slice_id_width) {
      case 1: return p.slice_ids[i];
      case 2: return LoadU16(p.slice_ids + 2 * i);
      default: return LoadU32(p.slice_ids + 4 * i);
    }
  }

  static void BuildSpread(PairView* p) {
    size_t total = 0;
    for (int j = 0; j < 6; ++j) total += p->axis_cells[j];
    p->spread_store.assign(total, 0);
    size_t at = 0;
    std::array<size_t, 6> start{};
    for (int j = 0; j < 6; ++j) {
      start[j] = at;
      at += p->axis_cells[j];
    }
    for (int i = 0; i < p->space.axes(); ++i) {
      const int j = p->key_axes[i];
      uint32_t index[kMaxMortonAxes] = {};
      for (uint32_t v = 0; v < p->axis_cells[j]; ++v) {
        index[i] = v;
        p->spread_store[start[j] + v] = p->space.Encode(index);
      }
    }
    for (int j = 0; j < 6; ++j) p->spread[j] = p->spread_store.data() + start[j];
  }

  const uint8_t* d_;
  uint64_t size_;
  TableView* t_;
  std::string* detail_;
  uint64_t dir_offset_ = 0, content_end_ = 0;
  uint32_t section_count_ = 0;
  SectionInfo meta_;
  uint64_t strings_begin_ = 0;
  uint64_t bitmap_budget_ = 0;
};

}  // namespace

int ParseTable(const uint8_t* data, uint64_t size, TableView* out, std::string* detail) {
  return ParseTable(data, size, out, detail, kBitmapBudgetBytes);
}

int ParseTable(const uint8_t* data, uint64_t size, TableView* out, std::string* detail,
               uint64_t bitmap_budget_bytes) {
  try {
    return Parser(data, size, out, detail, bitmap_budget_bytes).Run();
  } catch (const std::bad_alloc&) {
    *detail = "out of memory while opening the table";
    return CTAB_E_NOMEM;
  }
}

}  // namespace ctab::rt
