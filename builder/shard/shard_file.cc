// Writes and reads the shard file whose layout shard_file.h draws.
#include "builder/shard/shard_file.h"

#include <cmath>
#include <cstring>
#include <type_traits>
#include <vector>

#include "common/le_coding.h"
#include "common/morton.h"
#include "common/xxhash64.h"

namespace ctab {

namespace {

// Appends little-endian fields. Arrays go in one append on a little-endian
// host (their memory already is the file's bytes), so that serialising a
// shard of megabytes costs a copy, not a call per byte.
class Writer {
 public:
  void Bytes(const void* p, size_t n) { out_.append(static_cast<const char*>(p), n); }
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(uint32_t v) { PutU32(&out_, v); }
  void U64(uint64_t v) { PutU64(&out_, v); }
  void F64(double d) { PutF64(&out_, d); }
  void Str(const std::string& s) {
    U32(static_cast<uint32_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  template <typename T>
  void Array(const std::vector<T>& v) {
    static_assert(std::is_integral_v<T> && std::is_unsigned_v<T>);
    if constexpr (kHostIsLittleEndian) {
      Bytes(v.data(), v.size() * sizeof(T));
    } else {
      for (T x : v) PutLe(&out_, x);
    }
  }
  void Reserve(size_t n) { out_.reserve(n); }
  std::string& out() { return out_; }

 private:
  std::string out_;
};

// Bounds-checked reader: after the first failure every read returns 0 and
// ok() is false, so parsing code checks once per section.
class Reader {
 public:
  Reader(const std::string& s, size_t end) : s_(s), end_(end) {}
  bool ok() const { return ok_; }
  size_t pos() const { return pos_; }
  bool Need(uint64_t n) {
    if (!ok_ || n > end_ - pos_) ok_ = false;
    return ok_;
  }
  uint8_t U8() { return Need(1) ? static_cast<uint8_t>(s_[pos_++]) : 0; }
  uint32_t U32() {
    if (!Need(4)) return 0;
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t{static_cast<uint8_t>(s_[pos_ + i])} << (8 * i);
    pos_ += 4;
    return v;
  }
  uint64_t U64() {
    if (!Need(8)) return 0;
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t{static_cast<uint8_t>(s_[pos_ + i])} << (8 * i);
    pos_ += 8;
    return v;
  }
  double F64() {
    const uint64_t v = U64();
    double d;
    std::memcpy(&d, &v, 8);
    return d;
  }
  std::string Str() {
    const uint32_t n = U32();
    if (!Need(n)) return {};
    std::string r = s_.substr(pos_, n);
    pos_ += n;
    return r;
  }
  // Fills `v` (already sized) from the next v.size() little-endian values;
  // one copy on a little-endian host.
  template <typename T>
  void Array(std::vector<T>* v) {
    static_assert(std::is_integral_v<T> && std::is_unsigned_v<T>);
    const uint64_t n = uint64_t{v->size()} * sizeof(T);
    if (!Need(n)) return;
    if constexpr (kHostIsLittleEndian) {
      std::memcpy(v->data(), s_.data() + pos_, n);
    } else {
      for (size_t i = 0; i < v->size(); ++i) (*v)[i] = LoadLe<T>(s_.data() + pos_ + i * sizeof(T));
    }
    pos_ += n;
  }

 private:
  const std::string& s_;
  size_t end_;
  size_t pos_ = 0;
  bool ok_ = true;
};

// Upper bounds that keep a corrupt count from allocating absurd memory;
// far above any real build (1024 robots, 2^40 nodes would be a 13 TB file
// and is refused by the size check anyway).
constexpr uint32_t kMaxRobots = 1024;

}  // namespace

uint64_t OptionsFingerprint(Layout layout, const std::vector<int>& split, uint32_t threshold,
                            SymmetryMode symmetry, const SweptOptions& swept,
                            const std::string& builder_version) {
  Writer w;
  w.U32(kShardFormatVersion);
  w.U32(static_cast<uint32_t>(LayoutDims(layout)));
  w.U32(static_cast<uint32_t>(split.size()));
  for (int s : split) w.U32(static_cast<uint32_t>(s));
  w.U32(threshold);
  w.U32(symmetry == SymmetryMode::kOff ? 1u : 0u);
  w.U32(static_cast<uint32_t>(swept.subdivisions));
  w.Str(builder_version);
  return Xxh64(w.out().data(), w.out().size());
}

std::string SerializeShard(const ShardFile& f) {
  Writer w;
  // The arrays are nearly all of it: one allocation (the rest is headers).
  size_t arrays = 0;
  for (const ShardPair& p : f.pairs) {
    arrays += p.nodes.dict.data().size() * 8 + p.nodes.size() * 13;
  }
  w.Reserve(arrays + 4096);
  w.Bytes(kShardMagic, 8);
  w.U32(kShardFormatVersion);
  w.U32(0);
  w.U64(f.config_hash);
  w.U64(f.options_fingerprint);
  w.U32(f.shard_index);
  w.U32(f.shard_count);
  w.Str(f.cell);
  w.Str(f.builder_version);
  for (uint32_t g : f.grid) w.U32(g);
  w.U32(static_cast<uint32_t>(LayoutDims(f.layout)));
  w.U32(f.threshold);
  w.U32(f.symmetry == SymmetryMode::kOff ? 1u : 0u);
  w.U32(f.subdivisions);
  w.U32(static_cast<uint32_t>(f.split.size()));
  for (int i = 0; i < 2; ++i) w.U32(i < static_cast<int>(f.split.size()) ? f.split[i] : 0u);
  w.U32(static_cast<uint32_t>(f.robots.size()));
  for (const RobotInfo& r : f.robots) {
    w.Str(r.name);
    for (double v : r.workspace_min) w.F64(v);
    for (double v : r.workspace_max) w.F64(v);
  }
  w.U32(static_cast<uint32_t>(f.pairs.size()));
  for (const ShardPair& p : f.pairs) {
    w.U32(p.space.robot_a);
    w.U32(p.space.robot_b);
    w.U32(p.space.folded ? 1u : 0u);
    for (uint32_t n : p.space.axis_cells) w.U32(n);
    const PayloadDict& d = p.nodes.dict;
    w.U32(d.words());
    w.U32(d.size());
    w.Array(d.data());
    w.U64(p.nodes.size());
    w.Array(p.nodes.codes);
    w.Array(p.nodes.levels);
    w.Array(p.nodes.ids);
  }
  const uint64_t sum = Xxh64(w.out().data(), w.out().size());
  w.U64(sum);
  return std::move(w.out());
}

Result<ShardFile> ParseShard(const std::string& bytes, const std::string& name) {
  auto corrupt = [&name](const std::string& what) {
    return Status::Corrupt(name + ": not a valid shard file: " + what);
  };
  if (bytes.size() < 8 + 8 || std::memcmp(bytes.data(), kShardMagic, 8) != 0) {
    return corrupt("bad magic (expected a ctab shard file)");
  }
  const size_t body = bytes.size() - 8;
  {
    uint64_t stored = 0;
    for (int i = 0; i < 8; ++i) {
      stored |= uint64_t{static_cast<uint8_t>(bytes[body + i])} << (8 * i);
    }
    if (stored != Xxh64(bytes.data(), body)) return corrupt("checksum mismatch");
  }
  Reader r(bytes, body);
  r.Need(8);
  for (int i = 0; i < 8; ++i) r.U8();
  const uint32_t version = r.U32();
  if (r.ok() && version != kShardFormatVersion) {
    return Status::Unsupported(name + ": shard format version " + std::to_string(version) +
                               ", this builder reads " + std::to_string(kShardFormatVersion));
  }
  const uint32_t flags = r.U32();
  if (flags != 0) return Status::Unsupported(name + ": unknown shard flags");
  ShardFile f;
  f.config_hash = r.U64();
  f.options_fingerprint = r.U64();
  f.shard_index = r.U32();
  f.shard_count = r.U32();
  f.cell = r.Str();
  f.builder_version = r.Str();
  for (auto& g : f.grid) g = r.U32();
  const uint32_t dims = r.U32();
  f.threshold = r.U32();
  const uint32_t sym = r.U32();
  f.subdivisions = r.U32();
  const uint32_t split_count = r.U32();
  const uint32_t split0 = r.U32(), split1 = r.U32();
  if (!r.ok()) return corrupt("truncated header");
  if (f.shard_count == 0 || f.shard_index >= f.shard_count) {
    return corrupt("shard index " + std::to_string(f.shard_index) + " of " +
                   std::to_string(f.shard_count));
  }
  for (uint32_t g : f.grid) {
    if (Log2Exact(g) < 1 || g > (1u << kMaxAxisBits)) return corrupt("bad grid");
  }
  if (dims != 4 && dims != 5 && dims != 6) return corrupt("bad layout");
  f.layout = static_cast<Layout>(dims);
  if (sym > 1) return corrupt("bad symmetry mode");
  f.symmetry = sym == 1 ? SymmetryMode::kOff : SymmetryMode::kAuto;
  if (split_count != 6 - dims) return corrupt("split count does not match the layout");
  const uint32_t split_raw[2] = {split0, split1};
  for (uint32_t i = 0; i < split_count; ++i) f.split.push_back(static_cast<int>(split_raw[i]));
  // The writer zeroes the unused slots: anything else is damage, and
  // accepting it would let two different files stand for one shard.
  for (uint32_t i = split_count; i < 2; ++i) {
    if (split_raw[i] != 0) return corrupt("unused split slot is not zero");
  }
  if (!ResolveSplitAxes(f.layout, f.split).ok()) return corrupt("bad split axes");
  const uint32_t robots = r.U32();
  if (!r.ok() || robots < 2 || robots > kMaxRobots) return corrupt("bad robot count");
  for (uint32_t i = 0; i < robots; ++i) {
    RobotInfo info;
    info.name = r.Str();
    for (double& v : info.workspace_min) v = r.F64();
    for (double& v : info.workspace_max) v = r.F64();
    f.robots.push_back(std::move(info));
  }
  const uint32_t pairs = r.U32();
  if (!r.ok()) return corrupt("truncated robot list");
  if (pairs > robots * (robots - 1) / 2) return corrupt("bad pair count");
  for (uint32_t p = 0; p < pairs; ++p) {
    const std::string where = "pair " + std::to_string(p) + ": ";
    const uint32_t a = r.U32(), b = r.U32(), folded = r.U32();
    std::array<uint32_t, 6> cells{};
    for (auto& c : cells) c = r.U32();
    if (!r.ok()) return corrupt(where + "truncated");
    if (a >= b || b >= robots || folded > 1) return corrupt(where + "bad robots");
    PairSpace space = MakePairSpace(a, b, f.layout, f.split, folded == 1, f.grid);
    if (space.axis_cells != cells) return corrupt(where + "axis cells do not match the grid");
    const uint32_t words = r.U32(), count = r.U32();
    if (!r.ok() || words != space.payload_words()) return corrupt(where + "bad payload size");
    if (!r.Need(uint64_t{count} * words * 8)) return corrupt(where + "truncated payloads");
    ShardPair sp{space, NodeList(words)};
    std::vector<uint64_t> w(words);
    const uint32_t bits = space.payload_bits();
    for (uint32_t i = 0; i < count; ++i) {
      r.Array(&w);
      if (bits % 64 != 0 && (w[words - 1] >> (bits % 64)) != 0) {
        return corrupt(where + "payload bits beyond the slice");
      }
      if (sp.nodes.dict.Intern(w.data()) != i) return corrupt(where + "empty or repeated payload");
    }
    const uint64_t n = r.U64();
    if (!r.ok() || !r.Need(n * 13)) return corrupt(where + "truncated nodes");
    sp.nodes.codes.resize(n);
    sp.nodes.levels.resize(n);
    sp.nodes.ids.resize(n);
    r.Array(&sp.nodes.codes);
    r.Array(&sp.nodes.levels);
    r.Array(&sp.nodes.ids);
    const MortonSpace& key = space.key;
    uint64_t next_free = 0;  // smallest code not covered by earlier nodes
    for (uint64_t k = 0; k < n; ++k) {
      const int l = sp.nodes.levels[k];
      const uint64_t c = sp.nodes.codes[k];
      if (l > key.max_level()) return corrupt(where + "node level out of range");
      const uint64_t span = uint64_t{1} << key.span_bits(l);
      if ((c & (span - 1)) != 0) return corrupt(where + "node not aligned to its level");
      if (key.total_bits() < 64 && c >= (uint64_t{1} << key.total_bits())) {
        return corrupt(where + "node code out of range");
      }
      if (k > 0 && c < next_free) return corrupt(where + "nodes unsorted or overlapping");
      next_free = c + span;
      if (sp.nodes.ids[k] >= count) return corrupt(where + "payload id out of range");
    }
    f.pairs.push_back(std::move(sp));
  }
  if (!r.ok()) return corrupt("truncated");
  if (r.pos() != body) return corrupt("trailing bytes");
  return f;
}

}  // namespace ctab
