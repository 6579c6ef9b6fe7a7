// robot_cells_file.h: the prepared robot cells survive the file bit for bit,
// a shard computed from them has the bytes of one computed from scratch, and
// every damaged or foreign file is refused with an error naming what is
// wrong.
#include "builder/sample/robot_cells_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "common/le_coding.h"
#include "common/xxhash64.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {

using testing::LoadConfig;

// Bit patterns of every double of robot r's arrays, in the accessors' order
// (an independent walk: it does not use the file's own encoding).
std::vector<uint64_t> Bits(const RobotCells& rc) {
  std::vector<uint64_t> out;
  auto put = [&out](double d) {
    uint64_t v;
    std::memcpy(&v, &d, 8);
    out.push_back(v);
  };
  auto put_aabb = [&put](const Aabb& b) {
    for (int i = 0; i < 3; ++i) put(b.lo[i]);
    for (int i = 0; i < 3; ++i) put(b.hi[i]);
  };
  for (uint64_t c = 0; c < rc.cell_count(); ++c) {
    for (int k = 0; k < rc.body_count(); ++k) {
      const Obb& o = rc.body(c, k);
      for (int i = 0; i < 3; ++i) put(o.center[i]);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) put(o.axes(i, j));
      }
      for (int i = 0; i < 3; ++i) put(o.half[i]);
      put_aabb(rc.body_aabbs(c)[k]);
    }
    put_aabb(rc.aabb(c));
  }
  return out;
}

void ExpectSameCells(const PreparedRobotCells& a, const PreparedRobotCells& b) {
  EXPECT_EQ(a.config_hash, b.config_hash);
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.swept.subdivisions, b.swept.subdivisions);
  EXPECT_EQ(a.builder_version, b.builder_version);
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (size_t r = 0; r < a.robots.size(); ++r) {
    SCOPED_TRACE("robot " + std::to_string(r));
    ASSERT_EQ(a.robots[r] == nullptr, b.robots[r] == nullptr);
    if (!a.robots[r]) continue;
    EXPECT_EQ(a.robots[r]->grid(), b.robots[r]->grid());
    EXPECT_EQ(a.robots[r]->body_count(), b.robots[r]->body_count());
    EXPECT_TRUE(Bits(*a.robots[r]) == Bits(*b.robots[r])) << "a double changed its bits";
  }
}

// A unique scratch directory, removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/robot-cells-test-XXXXXX";
    EXPECT_NE(mkdtemp(pattern.data()), nullptr);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good());
}

Status CheckFor(const PreparedRobotCells& cells, const CellConfig& config) {
  std::vector<int> needed, bodies;
  for (size_t r = 0; r < config.robots.size(); ++r) {
    needed.push_back(static_cast<int>(r));
    bodies.push_back(3 + static_cast<int>(config.robots[r].tools.size()));
  }
  return CheckRobotCellsFor(cells, config, SweptOptions{}, needed, bodies, "test cells");
}

struct RoundTripCase {
  const char* name;
  const char* config;
  std::array<uint32_t, 3> grid;
  bool explicit_pair_01;  // pairs: [[0, 1]] only (robot 2 of three is not needed)
};

TEST(RobotCellsFile, RoundTripIsBitIdentical) {
  const RoundTripCase kCases[] = {
      {"two_delta_4", "two_delta", {4, 4, 4}, false},
      {"two_delta_uneven", "two_delta", {3, 5, 2}, false},
      {"three_delta_line_4", "three_delta_line", {4, 4, 4}, false},
      {"three_delta_line_one_pair", "three_delta_line", {3, 3, 3}, true},
  };
  ScratchDir dir;
  for (const RoundTripCase& c : kCases) {
    SCOPED_TRACE(c.name);
    CellConfig config = LoadConfig(c.config, c.grid);
    if (c.explicit_pair_01) {
      config.pairs_auto = false;
      config.pairs = {{0, 1}};
    }
    const PreparedRobotCells cells = PrepareRobotCells(config, SweptOptions{}, 2);
    if (c.explicit_pair_01) {
      ASSERT_EQ(cells.robots.size(), 3u);
      EXPECT_EQ(cells.robots[2], nullptr) << "a robot no pair needs was computed";
    }
    // Prepared cells are what Compute returns for each robot.
    for (size_t r = 0; r < cells.robots.size(); ++r) {
      if (!cells.robots[r]) continue;
      const RobotCells direct =
          RobotCells::Compute(DeltaRobot(config.robots[r]), config.grid, SweptOptions{}, 1);
      EXPECT_TRUE(Bits(direct) == Bits(*cells.robots[r])) << "robot " << r;
    }
    const std::string bytes = SerializeRobotCells(cells);
    Result<PreparedRobotCells> parsed = ParseRobotCells(bytes.data(), bytes.size(), c.name);
    ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
    ExpectSameCells(cells, *parsed);
    EXPECT_EQ(SerializeRobotCells(*parsed), bytes) << "re-serialising changed the bytes";
    // The same through a file (the mmap path).
    const std::string path = dir.File(std::string(c.name) + ".ctabcells");
    WriteBytes(path, bytes);
    Result<PreparedRobotCells> read = ReadRobotCellsFile(path);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    ExpectSameCells(cells, *read);
    // WriteRobotCellsFile (filled in place through a mapping) writes
    // exactly these bytes, and leaves no temporary file behind.
    const std::string written = dir.File(std::string(c.name) + ".written");
    ASSERT_TRUE(WriteRobotCellsFile(cells, written).ok());
    std::ifstream in(written, std::ios::binary);
    const std::string file_bytes((std::istreambuf_iterator<char>(in)),
                                 std::istreambuf_iterator<char>());
    EXPECT_TRUE(file_bytes == bytes) << "WriteRobotCellsFile differs from SerializeRobotCells";
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
      EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
    }
  }
}

TEST(RobotCellsFile, ShardFromReadCellsHasTheBytesOfAShardFromScratch) {
  const CellConfig config = LoadConfig("two_delta", {4, 4, 4});
  BuildOptions options;
  options.threads = 2;
  const std::string bytes = SerializeRobotCells(PrepareRobotCells(config, options.swept, 2));
  Result<PreparedRobotCells> read = ParseRobotCells(bytes.data(), bytes.size(), "cells");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  for (uint32_t k = 0; k < 3; ++k) {
    Result<std::string> scratch = ComputeShard(config, options, {k, 3});
    Result<std::string> shared = ComputeShard(config, options, {k, 3}, *read);
    ASSERT_TRUE(scratch.ok() && shared.ok());
    EXPECT_TRUE(*scratch == *shared) << "shard " << k << " differs";
  }
}

// Every refusal, by name. Each case damages or replaces the file of
// two_delta at 4 per axis and states what the error must say.
class RobotCellsFileRefusal : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = LoadConfig("two_delta", {4, 4, 4});
    cells_ = PrepareRobotCells(config_, SweptOptions{}, 2);
    bytes_ = SerializeRobotCells(cells_);
  }
  // Recomputes the trailing checksum, so that a case reaches the check
  // after it.
  static void Reseal(std::string* b) {
    b->resize(b->size() - 8);
    PutU64(b, Xxh64(b->data(), b->size()));
  }
  static Status Parse(const std::string& b) {
    return ParseRobotCells(b.data(), b.size(), "cells.bin").status();
  }

  CellConfig config_;
  PreparedRobotCells cells_;
  std::string bytes_;
};

TEST_F(RobotCellsFileRefusal, Truncated) {
  for (size_t keep : {size_t{0}, size_t{5}, size_t{47}, size_t{60}, bytes_.size() / 2,
                      bytes_.size() - 9, bytes_.size() - 1}) {
    SCOPED_TRACE(keep);
    const Status s = Parse(bytes_.substr(0, keep));
    EXPECT_EQ(s.code(), StatusCode::kCorrupt) << s.ToString();
    EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.ToString();
    EXPECT_NE(s.message().find("cells.bin"), std::string::npos) << s.ToString();
  }
  // Appended bytes are refused as well.
  const Status s = Parse(bytes_ + "x");
  EXPECT_EQ(s.code(), StatusCode::kCorrupt);
  EXPECT_NE(s.message().find("trailing bytes"), std::string::npos) << s.ToString();
}

TEST_F(RobotCellsFileRefusal, FlippedByte) {
  // Magic, version, config hash, grid, body count, first double, a middle
  // double, the last double, the checksum itself: one bit each.
  const size_t n = bytes_.size();
  struct Flip {
    const char* name;
    size_t at;
    const char* says;
  };
  const Flip kFlips[] = {
      {"magic", 0, "bad magic"},
      {"version", 8, "format version"},
      {"config_hash", 17, "checksum"},
      // 4 -> 5 cells on x (more bytes than the file has), 3 -> 2 bodies
      // (fewer): the size no longer fits the header.
      {"grid", 24, "truncated"},
      {"body_count", 48 + cells_.builder_version.size() + 4, "trailing bytes"},
      {"first_double", 48 + cells_.builder_version.size() + 16, "checksum"},
      {"middle_double", n / 2, "checksum"},
      {"last_double", n - 9, "checksum"},
      {"checksum", n - 1, "checksum"},
  };
  for (const Flip& f : kFlips) {
    SCOPED_TRACE(f.name);
    std::string b = bytes_;
    b[f.at] = static_cast<char>(b[f.at] ^ 0x01);
    const Status s = Parse(b);
    EXPECT_FALSE(s.ok());
    EXPECT_TRUE(s.code() == StatusCode::kCorrupt || s.code() == StatusCode::kUnsupported)
        << s.ToString();
    EXPECT_NE(s.message().find(f.says), std::string::npos) << s.ToString();
  }
}

TEST_F(RobotCellsFileRefusal, ForeignConfig) {
  // Another cell name: another config hash, same grid and robots.
  CellConfig other = config_;
  other.cell = "another_cell";
  ASSERT_NE(ConfigHash(other), ConfigHash(config_));
  Result<PreparedRobotCells> parsed = ParseRobotCells(bytes_.data(), bytes_.size(), "cells.bin");
  ASSERT_TRUE(parsed.ok());
  const Status s = CheckFor(*parsed, other);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("config hash"), std::string::npos) << s.ToString();
  // ... and ComputeShard refuses to build from them.
  BuildOptions options;
  options.threads = 1;
  Result<std::string> shard = ComputeShard(other, options, {0, 1}, *parsed);
  EXPECT_EQ(shard.status().code(), StatusCode::kMismatch) << shard.status().ToString();
  // The matching config is accepted (the check can pass).
  EXPECT_TRUE(CheckFor(*parsed, config_).ok()) << CheckFor(*parsed, config_).ToString();
}

TEST_F(RobotCellsFileRefusal, WrongGrid) {
  // Cells of a 3-per-axis grid labelled with this config's hash: only the
  // grid gives them away.
  const CellConfig coarse = LoadConfig("two_delta", {3, 3, 3});
  PreparedRobotCells wrong = PrepareRobotCells(coarse, SweptOptions{}, 2);
  wrong.config_hash = ConfigHash(config_);
  const std::string b = SerializeRobotCells(wrong);
  Result<PreparedRobotCells> parsed = ParseRobotCells(b.data(), b.size(), "cells.bin");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  const Status s = CheckFor(*parsed, config_);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("grid 3x3x3"), std::string::npos) << s.ToString();
  EXPECT_NE(s.message().find("4x4x4"), std::string::npos) << s.ToString();
}

TEST_F(RobotCellsFileRefusal, OtherSweptOptionsOrBuilder) {
  PreparedRobotCells other = cells_;
  other.swept.subdivisions = 2;
  Status s = CheckFor(other, config_);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("subdivisions"), std::string::npos) << s.ToString();
  other = cells_;
  other.builder_version = "ctab 0.0.0-other";
  s = CheckFor(other, config_);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("ctab 0.0.0-other"), std::string::npos) << s.ToString();
}

TEST_F(RobotCellsFileRefusal, MissingRobotOrBodyCount) {
  PreparedRobotCells other = cells_;
  other.robots[1] = nullptr;
  Status s = CheckFor(other, config_);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("robot 1 is missing"), std::string::npos) << s.ToString();
  CellConfig more_tools = config_;
  more_tools.robots[0].tools.push_back(
      more_tools.robots[0].tools.empty() ? ToolBox{} : more_tools.robots[0].tools.front());
  // Same hash on purpose: only the body count differs.
  other = cells_;
  other.config_hash = ConfigHash(more_tools);
  s = CheckFor(other, more_tools);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("bodies"), std::string::npos) << s.ToString();
}

TEST_F(RobotCellsFileRefusal, UnknownVersionOrFlags) {
  std::string b = bytes_;
  StoreU32At(&b, 8, kRobotCellsFormatVersion + 1);
  Reseal(&b);
  Status s = Parse(b);
  EXPECT_EQ(s.code(), StatusCode::kUnsupported) << s.ToString();
  b = bytes_;
  StoreU32At(&b, 12, 1);
  Reseal(&b);
  s = Parse(b);
  EXPECT_EQ(s.code(), StatusCode::kUnsupported) << s.ToString();
}

// Damage behind a re-made checksum (what a fuzzer finds first) never
// crashes the parser: a damaged file is refused, or parsed into cells that
// serialize back to exactly the damaged bytes (nothing accepted is silently
// changed). Every byte of the header and robot records, then every 61st
// byte of the arrays (a prime stride: every field offset of the 15- and
// 6-double records is hit), each with three masks.
TEST_F(RobotCellsFileRefusal, DamageBehindAValidChecksumIsRefusedOrKeptExactly) {
  // Header and robot records: 48 fixed bytes, the builder version, 8 per
  // robot (robot_cells_file.h).
  const size_t kHeaderBytes = 48 + RobotCellsBuilderVersion().size() + 8 * config_.robots.size();
  constexpr size_t kStride = 61;
  const uint8_t kMasks[] = {0x01, 0x80, 0xff};
  uint64_t refused = 0, header_refused = 0, header_tried = 0;
  for (size_t i = 0; i + 8 < bytes_.size(); i += i < kHeaderBytes ? 1 : kStride) {
    for (uint8_t m : kMasks) {
      std::string b = bytes_;
      b[i] = static_cast<char>(b[i] ^ m);
      Reseal(&b);
      Result<PreparedRobotCells> parsed = ParseRobotCells(b.data(), b.size(), "cells.bin");
      if (i < kHeaderBytes) ++header_tried;
      if (!parsed.ok()) {
        ++refused;
        if (i < kHeaderBytes) ++header_refused;
        continue;
      }
      EXPECT_TRUE(SerializeRobotCells(*parsed) == b)
          << "byte " << i << " ^ " << int{m} << ": accepted but not kept exactly";
    }
  }
  // The header is counts, sizes, hashes and versions: most damage there
  // must be refused. The exceptions parse and are refused later, for the
  // build, by CheckRobotCellsFor: the config hash, the swept subdivisions
  // and the builder version's text (about 22 of the header's bytes).
  EXPECT_GT(header_refused, header_tried / 2);
  EXPECT_GT(refused, 0u);
}

TEST_F(RobotCellsFileRefusal, MissingFile) {
  Result<PreparedRobotCells> r = ReadRobotCellsFile("/nonexistent/dir/cells.ctabcells");
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound) << r.status().ToString();
  ScratchDir dir;
  WriteBytes(dir.File("empty"), "");
  r = ReadRobotCellsFile(dir.File("empty"));
  EXPECT_EQ(r.status().code(), StatusCode::kCorrupt) << r.status().ToString();
}

}  // namespace
}  // namespace ctab
