// Writes the table file of schemas/table_format.md: version 2 for
// two-valued tables, version 3 for three-valued ones:
//
//   [header 64][META]([MODEL][CELL_BOUNDS])[pair 0 sections]...[pair P-1 sections]
//   ([BOUNDARY_CELLS 0][colliding set 0 sections]...)[BUILD_INFO]
//   [directory: 32 bytes per section][footer 64]
//
// 4D pairs: the content's bitmap slices are split by the canonical kind
// choice (fmt::SliceRowsAreIntervals): row-coded slices get the file ids
// [0, row_slice_count) in content order, bitmap slices the ids after, also
// in content order; the node slice ids are renumbered accordingly.
//
// every part starting at a multiple of 64, zero padded, little-endian. The
// content hash covers [0, offset of BUILD_INFO) so the build time does not
// change it. The reader (runtime/src/table_reader.cc) decodes what this writes.
#include "common/format/table_writer.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "common/le_coding.h"
#include "common/morton.h"
#include "common/format/table_format.h"
#include "common/xxhash64.h"

namespace ctab {
namespace {

namespace fmt = format;

struct DirEntry {
  uint32_t kind;
  uint32_t pair;
  uint64_t offset;
  uint64_t size;
  uint64_t checksum;
};

class SectionWriter {
 public:
  explicit SectionWriter(std::string* out) : out_(out) {}
  // Starts a section at the next 64-byte boundary.
  void Begin(uint32_t kind, uint32_t pair) {
    PadTo(out_, fmt::kAlignment);
    current_ = {kind, pair, out_->size(), 0, 0};
  }
  void End() {
    current_.size = out_->size() - current_.offset;
    current_.checksum = Xxh64(out_->data() + current_.offset, current_.size);
    dir_.push_back(current_);
  }
  const std::vector<DirEntry>& dir() const { return dir_; }

 private:
  std::string* out_;
  DirEntry current_{};
  std::vector<DirEntry> dir_;
};

bool IsPow2InRange(uint32_t n) { return n >= 2 && n <= 1024 && (n & (n - 1)) == 0; }

// A 4D pair's slice store as the file holds it (version 2).
struct FileSlices {
  std::vector<uint32_t> file_id;   // content slice id -> file slice id
  uint64_t row_count = 0;          // row-coded slices: file ids [0, row_count)
  std::vector<uint64_t> row_words; // ROW_SLICES: fmt::RowSliceWords words
  std::vector<uint64_t> bitmaps;   // SLICES: the bitmap slices in file order
};

// ORs the low `bits` bits of v into the LSB-first stream at bit `pos`
// (a field may straddle two words).
void PutStreamBits(std::vector<uint64_t>* w, uint64_t pos, uint64_t v, int bits) {
  const uint64_t at = pos % 64;
  (*w)[pos / 64] |= v << at;
  if (at + static_cast<uint64_t>(bits) > 64) (*w)[pos / 64 + 1] |= v >> (64 - at);
}

// REQUIRES: p is a 4D pair that passed CheckPair.
FileSlices EncodeFileSlices(const PairTable& p) {
  FileSlices out;
  const uint32_t count = p.slice_count(), rows = p.slice_rows, cols = p.slice_cols;
  const uint64_t w = fmt::SliceWords(rows, cols);
  const int field = fmt::RowFieldBits(cols);
  std::vector<uint8_t> row_coded(count);
  std::vector<uint32_t> lo(rows), hi(rows);
  for (uint32_t s = 0; s < count; ++s) {
    row_coded[s] = fmt::SliceRowsAreIntervals(&p.slice_words[s * w], rows, cols) ? 1 : 0;
    out.row_count += row_coded[s];
  }
  out.file_id.resize(count);
  out.row_words.assign(fmt::RowSliceWords(out.row_count, rows, cols), 0);
  uint32_t next_row = 0, next_bitmap = static_cast<uint32_t>(out.row_count);
  for (uint32_t s = 0; s < count; ++s) {
    const uint64_t* words = &p.slice_words[s * w];
    if (row_coded[s]) {
      fmt::SliceRowsAreIntervals(words, rows, cols, lo.data(), hi.data());
      for (uint32_t r = 0; r < rows; ++r) {
        const uint64_t pos = (uint64_t{next_row} * rows + r) * field;
        PutStreamBits(&out.row_words, pos, fmt::RowField(lo[r], hi[r], cols), field);
      }
      out.file_id[s] = next_row++;
    } else {
      out.bitmaps.insert(out.bitmaps.end(), words, words + w);
      out.file_id[s] = next_bitmap++;
    }
  }
  return out;
}

// The checks a reader would make on the structure, done here so a builder
// bug surfaces as an error at write time rather than as a table the runtime
// refuses. (The runtime still checks everything itself.)
Status CheckPair(const TableContent& c, const PairTable& p, size_t k) {
  const std::string where = "pair " + std::to_string(k) + ": ";
  if (p.robot_a >= p.robot_b || p.robot_b >= c.robots.size()) {
    return Status::InvalidArgument(where + "robot indices out of range or unordered");
  }
  const int dims = p.key_dims();
  if (dims != 4 && dims != 5 && dims != 6) return Status::InvalidArgument(where + "bad layout");
  for (int j = 0; j < 6; ++j) {
    uint32_t expect = c.grid[j % 3];
    if (j == 1 && p.folded) expect /= 2;
    if (p.axis_cells[j] != expect) {
      return Status::InvalidArgument(where + "axis_cells[" + std::to_string(j) +
                                     "] does not match grid and fold");
    }
  }
  if (dims <= 5 && p.split[0] > 5) return Status::InvalidArgument(where + "bad split axis");
  if (dims == 4 && (p.split[1] > 5 || p.split[1] == p.split[0])) {
    return Status::InvalidArgument(where + "bad second split axis");
  }
  const size_t n = p.codes.size();
  if (p.levels.size() != n) return Status::InvalidArgument(where + "levels/codes size mismatch");
  if (n > fmt::kMaxNodes) return Status::InvalidArgument(where + "too many nodes");
  for (size_t i = 1; i < n; ++i) {
    if (p.codes[i] <= p.codes[i - 1]) return Status::InvalidArgument(where + "codes not sorted");
  }
  if (dims == 5) {
    if (p.interval_offsets.size() != n + 1 || p.interval_offsets[0] != 0 ||
        p.interval_offsets[n] != p.intervals.size()) {
      return Status::InvalidArgument(where + "interval offsets inconsistent");
    }
    const uint32_t cells = p.axis_cells[p.split[0]];
    for (const CellInterval& iv : p.intervals) {
      if (iv.first > iv.last || iv.last >= cells) {
        return Status::InvalidArgument(where + "interval out of range");
      }
    }
  }
  if (dims == 4) {
    if (p.slice_rows != p.axis_cells[p.split[0]] || p.slice_cols != p.axis_cells[p.split[1]]) {
      return Status::InvalidArgument(where + "slice shape does not match split axes");
    }
    const uint64_t w = fmt::SliceWords(p.slice_rows, p.slice_cols);
    if (p.slice_words.size() % w != 0) return Status::InvalidArgument(where + "slice store size");
    const uint64_t bits = uint64_t{p.slice_rows} * p.slice_cols;
    if (bits % 64 != 0) {
      const uint64_t pad = ~((uint64_t{1} << (bits % 64)) - 1);
      for (size_t s = w - 1; s < p.slice_words.size(); s += w) {
        if ((p.slice_words[s] & pad) != 0) {
          return Status::InvalidArgument(where + "slice padding bits set");
        }
      }
    }
    if (p.slice_of_node.size() != n) return Status::InvalidArgument(where + "slice ids size");
    const uint32_t count = p.slice_count();
    for (uint32_t id : p.slice_of_node) {
      if (id >= count) return Status::InvalidArgument(where + "slice id out of range");
    }
  }
  return Status::Ok();
}

// A three-valued table's extra content, checked as CheckPair checks pairs.
Status CheckThreeValued(const TableContent& c) {
  if (c.colliding.size() != c.pairs.size()) {
    return Status::InvalidArgument("table: three-valued: one colliding set per pair needed");
  }
  for (size_t k = 0; k < c.pairs.size(); ++k) {
    const PairTable &p = c.pairs[k], &q = c.colliding[k];
    const int dims = p.key_dims();
    if (q.robot_a != p.robot_a || q.robot_b != p.robot_b || q.layout != p.layout ||
        q.folded != p.folded || q.axis_cells != p.axis_cells ||
        (dims <= 5 && q.split[0] != p.split[0]) || (dims == 4 && q.split[1] != p.split[1])) {
      return Status::InvalidArgument("table: pair " + std::to_string(k) +
                                     ": colliding set differs in robots, layout, split or fold");
    }
    CTAB_RETURN_IF_ERROR(CheckPair(c, q, k));
  }
  if (c.model.robots.size() != c.robots.size()) {
    return Status::InvalidArgument("table: three-valued: model robot count differs");
  }
  for (const ModelRobot& r : c.model.robots) {
    if (r.tools.size() > fmt::kMaxModelTools) {
      return Status::InvalidArgument("table: three-valued: more tools than the model allows");
    }
  }
  const CellBoundsContent& b = c.cell_bounds;
  if (!b.robots.empty()) {
    if (b.robots.size() != c.robots.size()) {
      return Status::InvalidArgument("table: cell bounds: robot count differs");
    }
    const uint64_t cells = uint64_t{c.grid[0]} * c.grid[1] * c.grid[2];
    for (size_t r = 0; r < b.robots.size(); ++r) {
      const uint64_t bodies = 3 + c.model.robots[r].tools.size();
      if (b.robots[r].size() != cells * bodies * fmt::kCellBoundsBoxSize) {
        return Status::InvalidArgument("table: cell bounds: robot " + std::to_string(r) +
                                       ": size is not cells x bodies x 6");
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(b.origin[a]) || !(std::isfinite(b.step[a]) && b.step[a] > 0)) {
        return Status::InvalidArgument("table: cell bounds: origin or step not finite and > 0");
      }
    }
  }
  return Status::Ok();
}

void PutStringRef(std::string* out, uint32_t* next, size_t len) {
  PutU32(out, *next);
  PutU32(out, static_cast<uint32_t>(len));
  *next += static_cast<uint32_t>(len);
}

// The 96-byte pair record of `p` (schemas/table_format.md, META): also the
// whole of a three-valued pair's BOUNDARY_CELLS section, for its colliding set.
void PutPairRecord(const PairTable& p, const FileSlices& slices, std::string* out) {
  const int dims = p.key_dims();
  PutU32(out, p.robot_a);
  PutU32(out, p.robot_b);
  PutU8(out, static_cast<uint8_t>(dims));
  PutU8(out, dims <= 5 ? p.split[0] : 0xFF);
  PutU8(out, dims == 4 ? p.split[1] : 0xFF);
  PutU8(out, p.folded ? fmt::kPairFolded : 0);
  PutU8(out, dims == 5 ? static_cast<uint8_t>(fmt::IntervalWidthFor(p.axis_cells[p.split[0]]))
                       : 0);
  PutU8(out, dims == 4 ? static_cast<uint8_t>(fmt::SliceIdWidthFor(p.slice_count())) : 0);
  PutU16(out, 0);
  for (uint32_t a : p.axis_cells) PutU32(out, a);
  PutU32(out, dims == 4 ? p.slice_rows : 0);
  PutU32(out, dims == 4 ? p.slice_cols : 0);
  PutU64(out, p.codes.size());
  PutU64(out, dims == 5 ? p.intervals.size() : 0);
  PutU64(out, dims == 4 ? p.slice_count() : 0);
  PutU64(out, p.colliding_cells);
  PutU64(out, p.cells_added_by_clustering);
  PutU64(out, dims == 4 ? slices.row_count : 0);  // row_slice_count (version 2)
}

// The MODEL section of a three-valued table (schemas/table_format.md).
void WriteModel(const TableContent& c, std::string* out) {
  const CellModel& m = c.model;
  PutU32(out, fmt::kModelDelta3Cell);
  PutU32(out, static_cast<uint32_t>(m.robots.size()));
  PutU32(out, m.pairs_auto ? fmt::kModelPairsAuto : 0);
  PutU32(out, static_cast<uint32_t>(m.listed_pairs.size()));
  for (const ModelRobot& r : m.robots) {
    PutU32(out, fmt::kModelRobotDelta3);
    PutU32(out, static_cast<uint32_t>(r.tools.size()));
    for (double v : {r.base_radius, r.upper_arm, r.lower_arm, r.plate_radius, r.lower_arm_width,
                     r.rod_radius}) {
      PutF64(out, v);
    }
    for (double v : r.position) PutF64(out, v);
    PutF64(out, r.yaw);
    for (const ModelTool& t : r.tools) {
      for (double v : t.center) PutF64(out, v);
      for (double v : t.half_extents) PutF64(out, v);
    }
  }
  for (const auto& p : m.listed_pairs) {
    PutU32(out, p[0]);
    PutU32(out, p[1]);
  }
}

// The CELL_BOUNDS section of a three-valued table (schemas/table_format.md).
void WriteCellBounds(const TableContent& c, std::string* out) {
  const CellBoundsContent& b = c.cell_bounds;
  PutU32(out, fmt::kCellBoundsWorldBytes);
  PutU32(out, static_cast<uint32_t>(b.robots.size()));
  PutU32(out, c.grid[0] * c.grid[1] * c.grid[2]);
  PutU32(out, 0);
  for (double v : b.origin) PutF64(out, v);
  for (double v : b.step) PutF64(out, v);  // 16 + 48 = kCellBoundsFixedSize bytes so far
  for (const std::vector<uint8_t>& r : b.robots) {
    out->append(reinterpret_cast<const char*>(r.data()), r.size());
  }
}

void WriteMeta(const TableContent& c, const std::vector<FileSlices>& slices, std::string* out) {
  const size_t start = out->size();
  PutU32(out, static_cast<uint32_t>(c.robots.size()));
  PutU32(out, static_cast<uint32_t>(c.pairs.size()));
  for (uint32_t g : c.grid) PutU32(out, g);
  PutU32(out, c.threshold);
  PutU64(out, c.config_hash);
  const size_t fixed = fmt::kMetaFixedSize + fmt::kRobotRecordSize * c.robots.size() +
                       fmt::kPairRecordSize * c.pairs.size();
  uint32_t next = static_cast<uint32_t>(fixed);
  PutStringRef(out, &next, c.cell.size());
  PutStringRef(out, &next, c.builder_version.size());
  for (const RobotInfo& r : c.robots) {
    for (double v : r.workspace_min) PutF64(out, v);
    for (double v : r.workspace_max) PutF64(out, v);
    PutStringRef(out, &next, r.name.size());
  }
  for (size_t k = 0; k < c.pairs.size(); ++k) PutPairRecord(c.pairs[k], slices[k], out);
  out->append(c.cell);
  out->append(c.builder_version);
  for (const RobotInfo& r : c.robots) out->append(r.name);
  (void)start;
}

void WritePair(const PairTable& p, const FileSlices& slices, uint32_t k, SectionWriter* sw,
               std::string* out) {
  const int dims = p.key_dims();
  sw->Begin(fmt::kSecCodes, k);
  for (uint64_t code : p.codes) PutU64(out, code);
  sw->End();
  sw->Begin(fmt::kSecLevels, k);
  for (uint8_t l : p.levels) PutU8(out, l);
  sw->End();
  if (dims == 5) {
    sw->Begin(fmt::kSecIntervalOffsets, k);
    for (uint32_t o : p.interval_offsets) PutU32(out, o);
    sw->End();
    sw->Begin(fmt::kSecIntervals, k);
    const int width = fmt::IntervalWidthFor(p.axis_cells[p.split[0]]);
    for (const CellInterval& iv : p.intervals) {
      if (width == 1) {
        PutU8(out, static_cast<uint8_t>(iv.first));
        PutU8(out, static_cast<uint8_t>(iv.last));
      } else {
        PutU16(out, iv.first);
        PutU16(out, iv.last);
      }
    }
    sw->End();
  }
  if (dims == 4) {
    sw->Begin(fmt::kSecSliceIds, k);
    const int width = fmt::SliceIdWidthFor(p.slice_count());
    for (uint32_t content_id : p.slice_of_node) {
      const uint32_t id = slices.file_id[content_id];
      if (width == 1) PutU8(out, static_cast<uint8_t>(id));
      else if (width == 2) PutU16(out, static_cast<uint16_t>(id));
      else PutU32(out, id);
    }
    sw->End();
    // SLICES (may be empty) before ROW_SLICES (never empty: the guard word),
    // so an empty section never starts at content_end.
    sw->Begin(fmt::kSecSlices, k);
    for (uint64_t w : slices.bitmaps) PutU64(out, w);
    sw->End();
    sw->Begin(fmt::kSecRowSlices, k);
    for (uint64_t w : slices.row_words) PutU64(out, w);
    sw->End();
  }
}

}  // namespace

Result<std::string> SerializeTable(const TableContent& c) {
  if (c.robots.size() < 2 || c.robots.size() > fmt::kMaxRobots) {
    return Status::InvalidArgument("table: robot count must be 2.." +
                                   std::to_string(fmt::kMaxRobots));
  }
  if (c.pairs.empty() || c.pairs.size() > fmt::kMaxPairs) {
    return Status::InvalidArgument("table: pair count must be 1.." +
                                   std::to_string(fmt::kMaxPairs));
  }
  for (uint32_t g : c.grid) {
    if (!IsPow2InRange(g)) return Status::InvalidArgument("table: grid counts must be 2^k, 2..1024");
  }
  for (const RobotInfo& r : c.robots) {
    for (int i = 0; i < 3; ++i) {
      if (!(std::isfinite(r.workspace_min[i]) && std::isfinite(r.workspace_max[i]) &&
            r.workspace_min[i] < r.workspace_max[i])) {
        return Status::InvalidArgument("table: robot " + r.name + ": bad workspace");
      }
    }
  }
  uint64_t required = 0;
  for (size_t k = 0; k < c.pairs.size(); ++k) {
    CTAB_RETURN_IF_ERROR(CheckPair(c, c.pairs[k], k));
    const int dims = c.pairs[k].key_dims();
    required |= dims == 6 ? fmt::kReqLayout6D : dims == 5 ? fmt::kReqLayout5D : fmt::kReqLayout4D;
    if (c.pairs[k].folded) required |= fmt::kReqSymmetryFold;
  }
  std::vector<FileSlices> slices(c.pairs.size());
  for (size_t k = 0; k < c.pairs.size(); ++k) {
    if (c.pairs[k].key_dims() == 4) slices[k] = EncodeFileSlices(c.pairs[k]);
  }
  std::vector<FileSlices> colliding_slices;
  if (c.three_valued) {
    CTAB_RETURN_IF_ERROR(CheckThreeValued(c));
    required |= fmt::kReqThreeValued;
    colliding_slices.resize(c.pairs.size());
    for (size_t k = 0; k < c.pairs.size(); ++k) {
      if (c.colliding[k].key_dims() == 4) colliding_slices[k] = EncodeFileSlices(c.colliding[k]);
    }
  }

  std::string out;
  PutU64(&out, fmt::kHeaderMagic);
  // Two-valued tables stay version 2, byte for byte what they were.
  PutU32(&out, c.three_valued ? fmt::kFormatVersion : fmt::kTwoValuedVersion);
  PutU32(&out, static_cast<uint32_t>(fmt::kHeaderSize));
  PutU64(&out, required);
  PutU64(&out, 0);  // optional features: none in version 2
  out.append(24, '\0');
  PutU64(&out, Xxh64(out.data(), fmt::kHdrChecksum));

  SectionWriter sw(&out);
  sw.Begin(fmt::kSecMeta, fmt::kGlobalSection);
  WriteMeta(c, slices, &out);
  sw.End();
  if (c.three_valued) {
    sw.Begin(fmt::kSecModel, fmt::kGlobalSection);
    WriteModel(c, &out);
    sw.End();
    if (!c.cell_bounds.robots.empty()) {
      sw.Begin(fmt::kSecCellBounds, fmt::kGlobalSection);
      WriteCellBounds(c, &out);
      sw.End();
    }
  }
  for (size_t k = 0; k < c.pairs.size(); ++k) {
    WritePair(c.pairs[k], slices[k], static_cast<uint32_t>(k), &sw, &out);
  }
  if (c.three_valued) {
    // Pair k's colliding set: its record (BOUNDARY_CELLS, pair k), then its
    // layout's sections under pair index P + k.
    const uint32_t count = static_cast<uint32_t>(c.pairs.size());
    for (uint32_t k = 0; k < count; ++k) {
      sw.Begin(fmt::kSecBoundaryCells, k);
      PutPairRecord(c.colliding[k], colliding_slices[k], &out);
      sw.End();
      WritePair(c.colliding[k], colliding_slices[k], count + k, &sw, &out);
    }
  }
  PadTo(&out, fmt::kAlignment);
  const uint64_t content_end = out.size();
  const uint64_t content_hash = Xxh64(out.data(), content_end);
  sw.Begin(fmt::kSecBuildInfo, fmt::kGlobalSection);
  PutI64(&out, c.build_time_unix);
  out.append(fmt::kBuildInfoSize - 8, '\0');
  sw.End();

  PadTo(&out, fmt::kAlignment);
  const uint64_t dir_offset = out.size();
  for (const DirEntry& e : sw.dir()) {
    PutU32(&out, e.kind);
    PutU32(&out, e.pair);
    PutU64(&out, e.offset);
    PutU64(&out, e.size);
    PutU64(&out, e.checksum);
  }
  const uint64_t dir_checksum = Xxh64(out.data() + dir_offset, out.size() - dir_offset);
  PadTo(&out, fmt::kAlignment);
  const size_t footer = out.size();
  PutU64(&out, dir_offset);
  PutU32(&out, static_cast<uint32_t>(sw.dir().size()));
  PutU32(&out, 0);
  PutU64(&out, dir_checksum);
  PutU64(&out, content_end);
  PutU64(&out, content_hash);
  PutU64(&out, footer + fmt::kFooterSize);
  PutU64(&out, Xxh64(out.data() + footer, fmt::kFtrChecksum));
  PutU64(&out, fmt::kFooterMagic);
  return out;
}

Status WriteTable(const TableContent& content, const std::string& path) {
  Result<std::string> bytes = SerializeTable(content);
  if (!bytes.ok()) return bytes.status();
  return WriteFileAtomically(path, *bytes);
}

}  // namespace ctab
