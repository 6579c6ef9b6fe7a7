// PreparedRobotCells and the file robot_cells_file.h draws.
#include "builder/sample/robot_cells_file.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cstdio>
#include <cstring>

#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "common/le_coding.h"
#include "common/xxhash64.h"

#ifndef CTAB_VERSION_STRING
#error "CTAB_VERSION_STRING must be defined by the build (CMakeLists.txt)"
#endif

namespace ctab {

namespace {

// Doubles per stored Obb (center 3, axes 9, half 3) and per Aabb (lo, hi).
constexpr uint64_t kObbDoubles = 15;
constexpr uint64_t kAabbDoubles = 6;
// Fixed header up to the builder version string, and the trailing checksum.
constexpr size_t kFixedHeaderBytes = 48;
constexpr size_t kChecksumBytes = 8;
// A grid axis has at most 2^16 cells here: far beyond any table (64 per
// axis is 6.9e10 6D cells) and small enough that every size product below
// fits in 64 bits (2^48 cells * 11 bodies * 21 doubles * 8 bytes < 2^64).
constexpr uint32_t kMaxAxisCells = 1u << 16;
// A builder version string is a short name; a longer length is corruption.
constexpr uint32_t kMaxVersionBytes = 4096;

std::string Hex(uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string GridText(const std::array<uint32_t, 3>& g) {
  return std::to_string(g[0]) + "x" + std::to_string(g[1]) + "x" + std::to_string(g[2]);
}

Eigen::Vector3d LoadVec(const char* p) {
  return Eigen::Vector3d(LoadF64(p), LoadF64(p + 8), LoadF64(p + 16));
}

Aabb LoadAabb(const char* p) {
  Aabb b;
  b.lo = LoadVec(p);
  b.hi = LoadVec(p + 24);
  return b;
}

// Bytes one robot's arrays take in the file.
uint64_t RobotBytes(uint64_t cells, uint32_t bodies) {
  return 8 * (cells * bodies * (kObbDoubles + kAabbDoubles) + cells * kAabbDoubles);
}

}  // namespace

const std::string& RobotCellsBuilderVersion() {
  static const std::string version = std::string("ctab ") + CTAB_VERSION_STRING;
  return version;
}

PreparedRobotCells PrepareRobotCells(const CellConfig& config, const SweptOptions& swept,
                                     int threads) {
  std::vector<DeltaRobot> robots;
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  const std::vector<RobotPair> pairs = PlanPairs(config, robots);
  std::vector<bool> needed(robots.size(), false);
  for (const RobotPair& p : pairs) needed[p.a] = needed[p.b] = true;
  std::vector<const DeltaRobot*> which;
  std::vector<size_t> index;
  for (size_t r = 0; r < robots.size(); ++r) {
    if (needed[r]) {
      which.push_back(&robots[r]);
      index.push_back(r);
    }
  }
  PreparedRobotCells out;
  out.config_hash = ConfigHash(config);
  out.grid = config.grid;
  out.swept = swept;
  out.builder_version = RobotCellsBuilderVersion();
  out.robots.resize(robots.size());
  std::vector<RobotCells> computed = RobotCells::ComputeAll(which, config.grid, swept, threads);
  for (size_t i = 0; i < index.size(); ++i) {
    out.robots[index[i]] = std::make_shared<const RobotCells>(std::move(computed[i]));
  }
  return out;
}

Status CheckRobotCellsFor(const PreparedRobotCells& cells, const CellConfig& config,
                          const SweptOptions& swept, const std::vector<int>& needed,
                          const std::vector<int>& body_counts, const std::string& name) {
  const std::string foreign = name + ": robot cells of another build: ";
  if (cells.grid != config.grid) {
    return Status::Mismatch(foreign + "computed for grid " + GridText(cells.grid) +
                            ", this build's grid is " + GridText(config.grid));
  }
  const uint64_t hash = ConfigHash(config);
  if (cells.config_hash != hash) {
    return Status::Mismatch(foreign + "computed for config hash " + Hex(cells.config_hash) +
                            ", this build's config hash is " + Hex(hash));
  }
  if (cells.swept.subdivisions != swept.subdivisions) {
    return Status::Mismatch(foreign + "computed with " + std::to_string(cells.swept.subdivisions) +
                            " swept subdivisions, this build uses " +
                            std::to_string(swept.subdivisions));
  }
  if (cells.builder_version != RobotCellsBuilderVersion()) {
    return Status::Mismatch(foreign + "computed by '" + cells.builder_version + "', this is '" +
                            RobotCellsBuilderVersion() + "'");
  }
  if (cells.robots.size() != config.robots.size()) {
    return Status::Mismatch(foreign + "it has " + std::to_string(cells.robots.size()) +
                            " robots, the config " + std::to_string(config.robots.size()));
  }
  for (int r : needed) {
    const RobotCells* rc =
        r >= 0 && static_cast<size_t>(r) < cells.robots.size() ? cells.robots[r].get() : nullptr;
    if (rc == nullptr) {
      return Status::Mismatch(foreign + "robot " + std::to_string(r) + " is missing");
    }
    if (rc->body_count() != body_counts[r]) {
      return Status::Mismatch(foreign + "robot " + std::to_string(r) + " has " +
                              std::to_string(rc->body_count()) + " bodies, the config " +
                              std::to_string(body_counts[r]));
    }
  }
  return Status::Ok();
}

namespace {

// Writes little-endian fields at a cursor into a buffer sized beforehand
// (RobotCellsFileSize), so that the same code fills a string or a file
// mapping.
class Cursor {
 public:
  explicit Cursor(char* p) : p_(p) {}
  template <typename T>
  void Le(T v) {
    v = ByteSwapIfBig(v);
    std::memcpy(p_, &v, sizeof(T));
    p_ += sizeof(T);
  }
  void U32(uint32_t v) { Le(v); }
  void U64(uint64_t v) { Le(v); }
  void F64(double v) { Le(std::bit_cast<uint64_t>(v)); }
  void Vec(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) F64(v[i]);
  }
  void Box(const Aabb& b) {
    Vec(b.lo);
    Vec(b.hi);
  }
  void Bytes(const char* data, size_t n) {
    std::memcpy(p_, data, n);
    p_ += n;
  }
  char* at() const { return p_; }

 private:
  char* p_;
};

size_t RobotCellsFileSize(const PreparedRobotCells& cells) {
  const uint64_t n = uint64_t{cells.grid[0]} * cells.grid[1] * cells.grid[2];
  size_t size =
      kFixedHeaderBytes + cells.builder_version.size() + 8 * cells.robots.size() + kChecksumBytes;
  for (const auto& r : cells.robots) {
    if (r) size += RobotBytes(n, static_cast<uint32_t>(r->body_count()));
  }
  return size;
}

// Fills the RobotCellsFileSize(cells) bytes at `out`, checksum included.
void EncodeRobotCells(const PreparedRobotCells& cells, char* out) {
  const uint64_t n = uint64_t{cells.grid[0]} * cells.grid[1] * cells.grid[2];
  Cursor c(out);
  c.Bytes(kRobotCellsMagic, sizeof kRobotCellsMagic);
  c.U32(kRobotCellsFormatVersion);
  c.U32(0);
  c.U64(cells.config_hash);
  for (uint32_t g : cells.grid) c.U32(g);
  c.U32(static_cast<uint32_t>(cells.swept.subdivisions));
  c.U32(static_cast<uint32_t>(cells.robots.size()));
  c.U32(static_cast<uint32_t>(cells.builder_version.size()));
  c.Bytes(cells.builder_version.data(), cells.builder_version.size());
  for (const auto& r : cells.robots) {
    c.U32(r ? 1 : 0);
    c.U32(r ? static_cast<uint32_t>(r->body_count()) : 0);
  }
  for (const auto& r : cells.robots) {
    if (!r) continue;
    const int nb = r->body_count();
    for (uint64_t cell = 0; cell < n; ++cell) {
      for (int k = 0; k < nb; ++k) {
        const Obb& o = r->body(cell, k);
        c.Vec(o.center);
        for (int i = 0; i < 9; ++i) c.F64(o.axes.data()[i]);  // column-major
        c.Vec(o.half);
      }
    }
    for (uint64_t cell = 0; cell < n; ++cell) {
      const Aabb* b = r->body_aabbs(cell);
      for (int k = 0; k < nb; ++k) c.Box(b[k]);
    }
    for (uint64_t cell = 0; cell < n; ++cell) c.Box(r->aabb(cell));
  }
  c.U64(Xxh64(out, static_cast<size_t>(c.at() - out)));
}

}  // namespace

std::string SerializeRobotCells(const PreparedRobotCells& cells) {
  std::string out(RobotCellsFileSize(cells), '\0');
  EncodeRobotCells(cells, out.data());
  return out;
}

Status WriteRobotCellsFile(const PreparedRobotCells& cells, const std::string& path) {
  const size_t size = RobotCellsFileSize(cells);
  // Unique per process; renamed over `path` once complete.
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  auto fail = [&](const std::string& what, int e) {
    unlink(tmp.c_str());
    return Status::IoError(tmp + ": " + what + ": " + std::strerror(e));
  };
  const int fd = open(tmp.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError(tmp + ": cannot create: " + std::strerror(errno));
  if (ftruncate(fd, static_cast<off_t>(size)) != 0) {
    const int e = errno;
    close(fd);
    return fail("ftruncate", e);
  }
  void* map = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (map == MAP_FAILED) {
    const int e = errno;
    close(fd);
    return fail("mmap", e);
  }
  EncodeRobotCells(cells, static_cast<char*>(map));
  munmap(map, size);  // the pages stay in the page cache for the readers
  if (close(fd) != 0) return fail("close", errno);
  if (rename(tmp.c_str(), path.c_str()) != 0) return fail("rename", errno);
  return Status::Ok();
}

Result<PreparedRobotCells> ParseRobotCells(const char* data, size_t size, const std::string& name) {
  auto corrupt = [&name](const std::string& what) {
    return Status::Corrupt(name + ": not a valid robot-cells file: " + what);
  };
  auto truncated = [&](uint64_t need) {
    return corrupt("truncated (" + std::to_string(size) + " bytes, the header needs at least " +
                   std::to_string(need) + ")");
  };
  if (size < sizeof kRobotCellsMagic ||
      std::memcmp(data, kRobotCellsMagic, sizeof kRobotCellsMagic) != 0) {
    if (size < sizeof kRobotCellsMagic) return truncated(kFixedHeaderBytes + kChecksumBytes);
    return corrupt("bad magic (expected \"CTABRCEL\")");
  }
  if (size < kFixedHeaderBytes + kChecksumBytes)
    return truncated(kFixedHeaderBytes + kChecksumBytes);
  const uint32_t version = LoadU32(data + 8);
  if (version != kRobotCellsFormatVersion) {
    return Status::Unsupported(name + ": robot-cells format version " + std::to_string(version) +
                               ", this builder reads version " +
                               std::to_string(kRobotCellsFormatVersion));
  }
  PreparedRobotCells out;
  out.config_hash = LoadU64(data + 16);
  for (int i = 0; i < 3; ++i) out.grid[i] = LoadU32(data + 24 + 4 * i);
  const uint32_t subdivisions = LoadU32(data + 36);
  const uint32_t robot_count = LoadU32(data + 40);
  const uint32_t version_bytes = LoadU32(data + 44);
  for (uint32_t g : out.grid) {
    if (g == 0 || g > kMaxAxisCells) return corrupt("grid " + GridText(out.grid) + " out of range");
  }
  if (version_bytes > kMaxVersionBytes) return corrupt("builder version length out of range");
  // Robot counts are bounded by the size itself (8 bytes each).
  const uint64_t table_end =
      kFixedHeaderBytes + uint64_t{version_bytes} + 8 * uint64_t{robot_count};
  if (table_end + kChecksumBytes > size) return truncated(table_end + kChecksumBytes);
  const uint64_t n = uint64_t{out.grid[0]} * out.grid[1] * out.grid[2];
  uint64_t expected = table_end + kChecksumBytes;
  std::vector<uint32_t> bodies(robot_count);
  for (uint32_t r = 0; r < robot_count; ++r) {
    const char* p = data + kFixedHeaderBytes + version_bytes + 8 * r;
    const uint32_t present = LoadU32(p);
    bodies[r] = LoadU32(p + 4);
    if (present > 1 || (present == 0 && bodies[r] != 0) ||
        (present == 1 && (bodies[r] == 0 || bodies[r] > static_cast<uint32_t>(kMaxBodies)))) {
      return corrupt("robot " + std::to_string(r) + ": bad presence/body count");
    }
    if (present) expected += RobotBytes(n, bodies[r]);
  }
  if (size != expected) {
    return size < expected ? corrupt("truncated (" + std::to_string(size) + " bytes, expected " +
                                     std::to_string(expected) + ")")
                           : corrupt("trailing bytes (" + std::to_string(size) +
                                     " bytes, expected " + std::to_string(expected) + ")");
  }
  const uint64_t stored = LoadU64(data + size - kChecksumBytes);
  const uint64_t actual = Xxh64(data, size - kChecksumBytes);
  if (stored != actual) {
    return corrupt("checksum mismatch (stored " + Hex(stored) + ", computed " + Hex(actual) + ")");
  }
  if (LoadU32(data + 12) != 0) {
    return Status::Unsupported(name + ": robot-cells file uses flags this builder does not know");
  }
  out.swept.subdivisions = static_cast<int>(subdivisions);
  out.builder_version.assign(data + kFixedHeaderBytes, version_bytes);
  out.robots.resize(robot_count);
  const char* p = data + table_end;
  for (uint32_t r = 0; r < robot_count; ++r) {
    if (bodies[r] == 0) continue;
    const uint64_t nb = bodies[r];
    std::vector<Obb> obbs(n * nb);
    for (Obb& o : obbs) {
      o.center = LoadVec(p);
      for (int i = 0; i < 9; ++i) o.axes.data()[i] = LoadF64(p + 24 + 8 * i);
      o.half = LoadVec(p + 96);
      p += 8 * kObbDoubles;
    }
    std::vector<Aabb> body_aabbs(n * nb);
    for (Aabb& b : body_aabbs) {
      b = LoadAabb(p);
      p += 8 * kAabbDoubles;
    }
    std::vector<Aabb> cell_aabbs(n);
    for (Aabb& b : cell_aabbs) {
      b = LoadAabb(p);
      p += 8 * kAabbDoubles;
    }
    RobotCells rc = RobotCells::FromParts(out.grid, static_cast<int>(nb), std::move(obbs),
                                          std::move(body_aabbs), std::move(cell_aabbs));
    if (rc.cell_count() != n) return Status::Internal(name + ": RobotCells::FromParts refused");
    out.robots[r] = std::make_shared<const RobotCells>(std::move(rc));
  }
  return out;
}

Result<PreparedRobotCells> ReadRobotCellsFile(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT) return Status::NotFound(path + ": no such robot-cells file");
    return Status::IoError(path + ": cannot open: " + std::strerror(e));
  }
  struct stat st;
  if (fstat(fd, &st) != 0) {
    const int e = errno;
    close(fd);
    return Status::IoError(path + ": stat: " + std::strerror(e));
  }
  const size_t size = static_cast<size_t>(st.st_size);
  if (size == 0) {
    close(fd);
    return ParseRobotCells("", 0, path);
  }
  // MAP_POPULATE: the file was just written and sits in the page cache;
  // mapping it whole at once costs less than a fault per page.
  void* map = mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  const int map_errno = errno;
  close(fd);  // the mapping keeps the file
  if (map == MAP_FAILED) {
    return Status::IoError(path + ": mmap: " + std::strerror(map_errno));
  }
  // Read once front to back (checksum), then again to decode.
  madvise(map, size, MADV_SEQUENTIAL);
  Result<PreparedRobotCells> parsed = ParseRobotCells(static_cast<const char*>(map), size, path);
  munmap(map, size);
  return parsed;
}

}  // namespace ctab
