// ctab-build report CONFIG: the analog of the paper's Table III and Fig. 5 on
// our cells. Builds every layout (6D; 5D split z'; 4D with zz' and yy'
// slices at thresholds 0, 5, 10, 25, 50, 100, 150) through BuildTable and
// SerializeTable, and for each pair prints location codes, intervals, slices,
// bytes as stored, bytes by the paper's Table II formulas, cells added by
// clustering, and checks every layout against the 6D cells (no cell lost;
// t = 0 layouts mark exactly the same cells). Then the monotonicity measures
// (Table I's premise) and the xz -9 / zstd -19 size of the packed 6D bitmap.
// Writes DIR/report.csv, DIR/fig5.png (gnuplot) and DIR/slices_zz.png,
// DIR/slices_yy.png (the most used slices at t = 0).
#include <sys/stat.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "builder/encode/layout_encode.h"
#include "builder/report/compressed_size.h"
#include "builder/report/gray_png.h"
#include "builder/report/monotonicity.h"
#include "builder/sample/node_list.h"
#include "builder/sample/pair_space.h"
#include "common/format/table_writer.h"
#include "builder/config/cell_config.h"
#include "common/format/table_format.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"

namespace ctab {
namespace {

// The paper's thresholds (Table III, Fig. 5).
constexpr uint32_t kThresholds[] = {0, 5, 10, 25, 50, 100, 150};

struct Variant {
  Layout layout;
  std::vector<int> split;
  uint32_t threshold;
};

std::string LayoutName(const Variant& v) {
  switch (v.layout) {
    case Layout::k6D:
      return "6d";
    case Layout::k5D:
      return "5d";
    default:
      return "4d";
  }
}

bool WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(f);
}

// The `count` most used slices of a 4D pair, as a PNG mosaic: 8 per row, each
// cell `scale` pixels, collision black on white, a gray frame between.
Result<std::string> SliceMosaic(const PairTable& p, uint32_t count) {
  const uint32_t s = p.slice_count();
  std::vector<uint64_t> uses(s, 0);
  for (uint32_t id : p.slice_of_node) ++uses[id];
  std::vector<uint32_t> order(s);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t x, uint32_t y) { return uses[x] > uses[y]; });
  order.resize(std::min(count, s));
  const uint32_t scale = std::max<uint32_t>(1, 96 / std::max(p.slice_rows, p.slice_cols));
  const uint32_t per_row = 8, gap = 2;
  const uint32_t tile_w = p.slice_cols * scale + gap, tile_h = p.slice_rows * scale + gap;
  const uint32_t rows =
      std::max<uint32_t>(1, (static_cast<uint32_t>(order.size()) + per_row - 1) / per_row);
  const uint32_t width = per_row * tile_w + gap, height = rows * tile_h + gap;
  std::vector<uint8_t> px(size_t{width} * height, 128);
  const uint64_t w = (uint64_t{p.slice_rows} * p.slice_cols + 63) / 64;
  for (size_t k = 0; k < order.size(); ++k) {
    const uint32_t x0 = gap + static_cast<uint32_t>(k % per_row) * tile_w;
    const uint32_t y0 = gap + static_cast<uint32_t>(k / per_row) * tile_h;
    const uint64_t* sw = &p.slice_words[order[k] * w];
    for (uint32_t r = 0; r < p.slice_rows; ++r) {
      for (uint32_t c = 0; c < p.slice_cols; ++c) {
        const uint64_t bit = uint64_t{r} * p.slice_cols + c;
        const bool on = (sw[bit / 64] >> (bit % 64)) & 1;
        // Row 0 (lowest split[0] index) at the bottom, like a plot.
        const uint32_t py = y0 + (p.slice_rows - 1 - r) * scale;
        for (uint32_t dy = 0; dy < scale; ++dy) {
          for (uint32_t dx = 0; dx < scale; ++dx) {
            px[size_t{py + dy} * width + x0 + c * scale + dx] = on ? 0 : 255;
          }
        }
      }
    }
  }
  return EncodeGrayPng(width, height, px);
}

// The t > 0 table from the t = 0 one, through the builder's own encoder
// (EncodePairTable clusters and re-condenses exactly as BuildTable does
// after sampling), so the 6D space is sampled once per split, not once per
// t. --rebuild-each runs BuildTable for every t instead; report_test checks
// that both give the same rows.
Result<TableContent> Recluster(const TableContent& t0, uint32_t threshold) {
  TableContent out = t0;
  out.threshold = threshold;
  for (size_t k = 0; k < t0.pairs.size(); ++k) {
    const PairTable& p = t0.pairs[k];
    if (p.layout != Layout::k4D) continue;
    const PairSpace space =
        MakePairSpace(p.robot_a, p.robot_b, p.layout, {p.split[0], p.split[1]}, p.folded, t0.grid);
    const uint32_t w = space.payload_words();
    NodeList nodes(w);
    for (size_t n = 0; n < p.codes.size(); ++n) {
      const uint32_t id = nodes.dict.Intern(&p.slice_words[uint64_t{p.slice_of_node[n]} * w]);
      if (id == kEmptyPayload) return Status::Internal("report: empty slice in a 4D table");
      nodes.Push(p.codes[n], p.levels[n], id);
    }
    Status st = EncodePairTable(space, nodes, threshold, &out.pairs[k]);
    if (!st.ok()) return st;
  }
  return out;
}

// ---- rows ----

struct Row {
  uint32_t pair = 0;
  std::string pair_name, layout, split;
  uint32_t threshold = 0;
  bool folded = false;
  uint64_t codes = 0, intervals = 0, slices = 0, slice_cells = 0, row_coded = 0;
  uint64_t file_bytes = 0, pair_bytes = 0, paper_bytes = 0;
  uint64_t colliding = 0, added_recorded = 0, added_decoded = 0, lost = 0;
  double build_seconds = 0;
};

uint64_t PaperBytes(const PairTable& p) {
  const uint64_t m = p.codes.size();
  switch (p.layout) {
    case Layout::k6D:
      return 8 * m + 64;
    case Layout::k5D:
      return 12 * m + 16 * p.intervals.size() + 64;
    default: {
      const uint64_t b2 = uint64_t{p.slice_rows} * p.slice_cols;
      const uint64_t b = std::max(p.slice_rows, p.slice_cols);
      return 8 * m + (uint64_t{p.slice_count()} * b2 + 7) / 8 + 8 * b + 76;
    }
  }
}

// Bytes the pair takes in the file: the file's size minus the size of the
// same content with this pair's nodes and payload removed (format-agnostic).
Result<uint64_t> PairBytes(const TableContent& content, size_t k, uint64_t file_bytes) {
  TableContent empty = content;
  PairTable& p = empty.pairs[k];
  p.codes.clear();
  p.levels.clear();
  p.interval_offsets.assign(p.layout == Layout::k5D ? 1 : 0, 0);
  p.intervals.clear();
  p.slice_of_node.clear();
  p.slice_words.clear();
  p.colliding_cells = 0;
  p.cells_added_by_clustering = 0;
  Result<std::string> bytes = SerializeTable(empty);
  if (!bytes.ok()) return bytes.status();
  return file_bytes - bytes.value().size();
}

// Slices the file stores row-coded (format version 2: every row one
// interval or empty, schemas/table_format.md), by the writer's own rule.
uint64_t RowCodedSlices(const PairTable& p) {
  const uint64_t w = format::SliceWords(p.slice_rows, p.slice_cols);
  uint64_t n = 0;
  for (uint32_t s = 0; s < p.slice_count(); ++s) {
    n += format::SliceRowsAreIntervals(&p.slice_words[s * w], p.slice_rows, p.slice_cols);
  }
  return n;
}

uint64_t CountAndNot(const PairBitmap& a, const PairBitmap& b) {  // |a \ b|
  uint64_t c = 0;
  for (size_t k = 0; k < a.words.size(); ++k) c += std::popcount(a.words[k] & ~b.words[k]);
  return c;
}

std::string Human(uint64_t v) {
  std::string s = std::to_string(v), out;
  for (size_t k = 0; k < s.size(); ++k) {
    if (k > 0 && (s.size() - k) % 3 == 0) out.push_back(',');
    out.push_back(s[k]);
  }
  return out;
}

double Share(uint64_t a, uint64_t b) { return b == 0 ? 0.0 : 100.0 * a / b; }

// The three-valued cells of the 4D zz' t = 0 table (what `ctab-build
// build` stores by default): per pair the not-free cells, the share proven
// colliding (answered by the table) and the boundary share (answered by
// the exact model at query time), and the bytes the colliding sets and the
// model add to the file.
Status PrintThreeValued(const CellConfig& config, const std::map<int, TableContent>& t0_tables,
                        const std::vector<std::string>& pair_names, int threads) {
  const auto it = t0_tables.find(2);
  if (it == t0_tables.end()) {
    std::printf("\nthree-valued cells: not measured (--rebuild-each keeps no t = 0 table)\n");
    return Status::Ok();
  }
  TableContent three = it->second;
  CTAB_RETURN_IF_ERROR(MakeThreeValued(config, threads, &three));
  Result<std::string> two_bytes = SerializeTable(it->second);
  if (!two_bytes.ok()) return two_bytes.status();
  Result<std::string> three_bytes = SerializeTable(three);
  if (!three_bytes.ok()) return three_bytes.status();
  std::printf("\nthree-valued cells (4d zz' t=0, the default table):\n");
  std::printf("%-12s %14s %14s %9s %14s %9s %9s\n", "pair", "not_free", "colliding", "col_%",
              "boundary", "bound_%", "of_6D_%");
  for (size_t k = 0; k < three.pairs.size(); ++k) {
    const uint64_t not_free = three.pairs[k].colliding_cells;
    const uint64_t colliding = three.colliding[k].colliding_cells;
    const std::string name = k < pair_names.size() ? pair_names[k] : "?";
    uint64_t space = 1;
    for (int j = 0; j < 3; ++j) space *= uint64_t{config.grid[j]} * config.grid[j];
    if (three.pairs[k].folded) space /= 2;
    std::printf("%-12s %14s %14s %8.2f%% %14s %8.2f%% %8.2f%%\n", name.c_str(),
                Human(not_free).c_str(), Human(colliding).c_str(), Share(colliding, not_free),
                Human(not_free - colliding).c_str(), Share(not_free - colliding, not_free),
                Share(not_free - colliding, space));
  }
  std::printf("  col_%%, bound_%%: of the not-free cells; of_6D_%%: the boundary cells' share of the\n"
              "  pair's 6D cells as stored (a folded pair stores half), which is about the share\n"
              "  of uniform queries the exact model answers;\n"
              "  file: %s bytes two-valued, %s three-valued (+%.3f%%)\n",
              Human(two_bytes->size()).c_str(), Human(three_bytes->size()).c_str(),
              Share(three_bytes->size() - two_bytes->size(), two_bytes->size()));
  return Status::Ok();
}

}  // namespace

int RunReport(int argc, char** argv) {
  std::string config_path, out_dir, compressor = "xz";
  int threads = 0;
  bool rebuild_each = false;
  auto app = cli::MakeApp(
      "ctab-build report",
      "Builds 6D, 5D (z') and 4D (zz', yy'; t = 0,5,10,25,50,100,150) tables of CONFIG\n"
      "and prints the paper's Table III analog; writes DIR/report.csv, DIR/fig5.png,\n"
      "DIR/slices_zz.png, DIR/slices_yy.png.\n"
      "t > 0 tables are re-encoded from the t = 0 one (same encoder as a build).");
  app->add_option("CONFIG", config_path, "the cell config (YAML)")->required();
  cli::AddOutput(*app, &out_dir, "DIR", "the output directory (default: report-<cell>)");
  cli::AddThreads(*app, &threads, "all cores");
  app->add_option("--compressor", compressor, "the yardstick's compressor (default xz -9)")
      ->check(CLI::IsMember({"xz", "zstd", "none"}).description(""))
      ->type_name("xz|zstd|none");
  app->add_flag("--rebuild-each", rebuild_each, "run a full build for every t instead");
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;
  Result<CellConfig> loaded = LoadCellConfig(config_path);
  if (!loaded.ok()) {
    std::fprintf(stderr, "report: %s\n", loaded.status().ToString().c_str());
    return 1;
  }
  const CellConfig& config = loaded.value();
  if (out_dir.empty()) out_dir = "report-" + config.cell;
  mkdir(out_dir.c_str(), 0755);  // an existing directory is fine

  std::vector<Variant> variants = {{Layout::k6D, {}, 0}, {Layout::k5D, {5}, 0}};
  for (const std::vector<int>& split : {std::vector<int>{2, 5}, std::vector<int>{1, 4}}) {
    for (uint32_t t : kThresholds) variants.push_back({Layout::k4D, split, t});
  }

  std::vector<Row> rows;
  std::map<int, TableContent> t0_tables;  // 4D t = 0 table per first split axis
  std::vector<PairBitmap> reference;      // per pair, from the 6D build
  std::vector<PairTable> zz0, yy0;        // t = 0 slices for the mosaics
  std::vector<std::string> pair_names;
  for (const Variant& v : variants) {
    BuildOptions options;
    options.table = config.table;
    options.table.layout = v.layout;
    options.table.split = v.split;
    options.table.threshold = v.threshold;
    options.threads = threads;
    const auto t0 = std::chrono::steady_clock::now();
    const bool derive = !rebuild_each && v.layout == Layout::k4D && v.threshold > 0;
    const bool keep = !rebuild_each && v.layout == Layout::k4D && v.threshold == 0;
    Result<TableContent> built =
        derive ? Recluster(t0_tables[v.split[0]], v.threshold) : BuildTable(config, options);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!built.ok()) {
      std::fprintf(stderr, "report: build %s: %s\n", LayoutName(v).c_str(),
                   built.status().ToString().c_str());
      return 1;
    }
    if (keep) t0_tables[v.split[0]] = built.value();
    const TableContent& content = built.value();
    std::fprintf(stderr, "report: built %s %s t=%u in %.1f s\n", LayoutName(v).c_str(),
                 v.split.empty() ? "-" : SplitAxesName(v.split).c_str(), v.threshold, secs);
    Result<std::string> file = SerializeTable(content);
    if (!file.ok()) {
      std::fprintf(stderr, "report: serialize: %s\n", file.status().ToString().c_str());
      return 1;
    }
    for (size_t k = 0; k < content.pairs.size(); ++k) {
      const PairTable& p = content.pairs[k];
      Result<PairBitmap> bm = DecodePairBitmap(p);
      if (!bm.ok()) {
        std::fprintf(stderr, "report: decode: %s\n", bm.status().ToString().c_str());
        return 1;
      }
      if (v.layout == Layout::k6D) {
        reference.push_back(std::move(bm).value());
        pair_names.push_back(content.robots[p.robot_a].name + "-" + content.robots[p.robot_b].name);
        continue;  // the row is added below with the reference's counts
      }
      Row r;
      r.pair = static_cast<uint32_t>(k);
      r.layout = LayoutName(v);
      r.split = SplitAxesName(v.split);
      r.threshold = v.threshold;
      r.folded = p.folded;
      r.codes = p.codes.size();
      r.intervals = p.intervals.size();
      r.slices = p.slice_count();
      r.slice_cells = uint64_t{p.slice_rows} * p.slice_cols;
      r.file_bytes = file.value().size();
      Result<uint64_t> pb = PairBytes(content, k, r.file_bytes);
      r.pair_bytes = pb.ok() ? pb.value() : 0;
      r.paper_bytes = PaperBytes(p);
      if (p.layout == Layout::k4D) r.row_coded = RowCodedSlices(p);
      r.added_recorded = p.cells_added_by_clustering;
      r.colliding = bm.value().Popcount();
      if (k < reference.size()) {
        r.lost = CountAndNot(reference[k], bm.value());
        r.added_decoded = CountAndNot(bm.value(), reference[k]);
      }
      r.build_seconds = secs;
      rows.push_back(r);
      if (v.layout == Layout::k4D && v.threshold == 0) (v.split[0] == 2 ? zz0 : yy0).push_back(p);
    }
    if (v.layout == Layout::k6D) {
      for (size_t k = 0; k < content.pairs.size(); ++k) {
        const PairTable& p = content.pairs[k];
        Row r;
        r.pair = static_cast<uint32_t>(k);
        r.layout.assign("6d");
        r.split.assign(1, '-');
        r.folded = p.folded;
        r.codes = p.codes.size();
        r.file_bytes = file.value().size();
        Result<uint64_t> pb = PairBytes(content, k, r.file_bytes);
        r.pair_bytes = pb.ok() ? pb.value() : 0;
        r.paper_bytes = PaperBytes(p);
        r.colliding = reference[k].Popcount();
        r.build_seconds = secs;
        rows.push_back(r);
      }
    }
  }
  for (Row& r : rows) r.pair_name = r.pair < pair_names.size() ? pair_names[r.pair] : "?";

  // Table III analog.
  std::printf("ctab-build report: %s (grid %u x %u x %u per robot)\n\n", config.cell.c_str(),
              config.grid[0], config.grid[1], config.grid[2]);
  std::printf("%-12s %-4s %-5s %4s %4s %10s %10s %8s %12s %12s %12s %7s %10s %5s %6s\n", "pair",
              "lay", "split", "t", "fold", "codes", "intervals", "slices", "file_B", "pair_B",
              "paper_B", "%6D", "added", "lost", "sec");
  std::map<uint32_t, uint64_t> six_d_bytes;
  for (const Row& r : rows) {
    if (r.layout == "6d") six_d_bytes[r.pair] = r.pair_bytes;
  }
  for (const Row& r : rows) {
    std::printf("%-12s %-4s %-5s %4u %4s %10s %10s %8s %12s %12s %12s %6.1f%% %10s %5s %6.2f\n",
                r.pair_name.c_str(), r.layout.c_str(), r.split.c_str(), r.threshold,
                r.folded ? "yes" : "no", Human(r.codes).c_str(), Human(r.intervals).c_str(),
                Human(r.slices).c_str(), Human(r.file_bytes).c_str(), Human(r.pair_bytes).c_str(),
                Human(r.paper_bytes).c_str(), Share(r.pair_bytes, six_d_bytes[r.pair]),
                Human(r.added_decoded).c_str(), Human(r.lost).c_str(), r.build_seconds);
  }
  for (const Row& r : rows) {
    if (r.layout == "4d") {
      std::printf("  %s 4d %s t=%u: %s of %s slices row-coded (%.2f%%), %.2f%% of 6D\n",
                  r.pair_name.c_str(), r.split.c_str(), r.threshold, Human(r.row_coded).c_str(),
                  Human(r.slices).c_str(), Share(r.row_coded, r.slices),
                  Share(r.pair_bytes, six_d_bytes[r.pair]));
    }
  }
  std::printf(
      "\n  pair_B: bytes the pair takes in the serialized table; paper_B: Table II\n"
      "  formulas (6D 8m+64, 5D 12m+16i+64, 4D 8m+s*b^2/8+8b+76, whatever the\n"
      "  file's slice coding); added: cells marked\n"
      "  beyond the 6D table (clustering's false positives, decoded); lost: 6D cells\n"
      "  the layout does not mark (must be 0).\n");
  bool ok = true;
  for (const Row& r : rows) {
    if (r.lost != 0) ok = false;
    if (r.threshold == 0 && r.added_decoded != 0) ok = false;
  }
  if (Status s = PrintThreeValued(config, t0_tables, pair_names, threads); !s.ok()) {
    std::fprintf(stderr, "report: three-valued: %s\n", s.ToString().c_str());
    return 1;
  }

  // Monotonicity and the compression yardstick, per pair.
  std::ofstream csv(out_dir + "/report.csv");
  csv << "pair,layout,split,threshold,folded,codes,intervals,slices,slice_cells,file_bytes,"
         "pair_bytes,paper_bytes,row_coded_slices,colliding_cells,added_recorded,added_"
         "decoded,lost_cells,"
         "build_seconds\n";
  for (const Row& r : rows) {
    csv << r.pair_name << ',' << r.layout << ',' << r.split << ',' << r.threshold << ','
        << (r.folded ? 1 : 0) << ',' << r.codes << ',' << r.intervals << ',' << r.slices << ','
        << r.slice_cells << ',' << r.file_bytes << ',' << r.pair_bytes << ',' << r.paper_bytes
        << ',' << r.row_coded << ',' << r.colliding << ',' << r.added_recorded << ','
        << r.added_decoded << ',' << r.lost << ',' << r.build_seconds << '\n';
  }
  static const char* kAxis[6] = {"x", "y", "z", "x'", "y'", "z'"};
  for (size_t k = 0; k < reference.size(); ++k) {
    const MonotonicityStats m = MeasureMonotonicity(reference[k]);
    std::printf("\nmonotonicity of %s (%s colliding cells of %s):\n", pair_names[k].c_str(),
                Human(m.colliding_cells).c_str(), Human(reference[k].cell_count()).c_str());
    std::printf("  1D lines with > 1 collision interval (of non-empty lines):");
    for (int a = 0; a < 6; ++a) {
      std::printf(" %s %.2f%%", kAxis[a], Share(m.lines_multi[a], m.lines_nonempty[a]));
      csv << "# monotonicity," << pair_names[k] << ",lines_" << kAxis[a] << ',' << m.lines_multi[a]
          << ',' << m.lines_nonempty[a] << '\n';
    }
    std::printf(
        "\n  2D slices not orthogonally convex: zz' %.2f%% (%s of %s), yy' %.2f%% (%s of %s)\n",
        Share(m.zz_slices_nonconvex, m.zz_slices_nonempty), Human(m.zz_slices_nonconvex).c_str(),
        Human(m.zz_slices_nonempty).c_str(), Share(m.yy_slices_nonconvex, m.yy_slices_nonempty),
        Human(m.yy_slices_nonconvex).c_str(), Human(m.yy_slices_nonempty).c_str());
    csv << "# monotonicity," << pair_names[k] << ",slices_zz," << m.zz_slices_nonconvex << ','
        << m.zz_slices_nonempty << '\n';
    csv << "# monotonicity," << pair_names[k] << ",slices_yy," << m.yy_slices_nonconvex << ','
        << m.yy_slices_nonempty << '\n';
    if (compressor != "none") {
      for (bool half : {false, true}) {
        const std::string packed = PackBitmap(reference[k], half);
        Result<uint64_t> z = CompressedSize(packed, compressor);
        if (!z.ok()) {
          std::printf("  yardstick: %s\n", z.status().ToString().c_str());
          break;
        }
        uint64_t best = ~uint64_t{0};
        std::string best_name;
        for (const Row& r : rows) {
          if (r.pair == k && (r.threshold == 0) && r.pair_bytes < best) {
            best = r.pair_bytes;
            best_name = r.layout + " " + r.split;
          }
        }
        std::printf(
            "  yardstick: packed 6D bitmap%s %s B, %s %s B; best lossless layout (%s) "
            "%s B = %.2fx of it\n",
            half ? " (a.y < n/2 half)" : "", Human(packed.size()).c_str(),
            compressor == "xz" ? "xz -9" : "zstd -19", Human(z.value()).c_str(), best_name.c_str(),
            Human(best).c_str(), static_cast<double>(best) / static_cast<double>(z.value()));
        csv << "# yardstick," << pair_names[k] << ',' << (half ? "half" : "full") << ','
            << compressor << ',' << packed.size() << ',' << z.value() << '\n';
      }
    }
  }
  csv.close();

  // Fig. 5: bytes vs t for zz' and yy' (pair 0).
  {
    std::ofstream dat(out_dir + "/fig5.dat");
    dat << "# t zz_pair_bytes yy_pair_bytes zz_paper yy_paper\n";
    for (uint32_t t : kThresholds) {
      uint64_t zz = 0, yy = 0, zzp = 0, yyp = 0;
      for (const Row& r : rows) {
        if (r.pair != 0 || r.layout != "4d" || r.threshold != t) continue;
        (r.split == "zz'" ? zz : yy) = r.pair_bytes;
        (r.split == "zz'" ? zzp : yyp) = r.paper_bytes;
      }
      dat << t << ' ' << zz << ' ' << yy << ' ' << zzp << ' ' << yyp << '\n';
    }
    dat.close();
    std::ofstream gp(out_dir + "/fig5.gp");
    gp << "set terminal pngcairo size 800,500\n"
       << "set output '" << out_dir << "/fig5.png'\n"
       << "set title 'ctab " << config.cell
       << ": 4D layout bytes vs threshold t (Fig. 5 analog)' noenhanced\n"
       << "set xlabel 't (cells)'\nset ylabel 'bytes (10^4)'\nset key top right\nset grid\n"
       << "plot '" << out_dir
       << "/fig5.dat' using 1:($2/1e4) with linespoints title \"zz' stored\", "
       << "'' using 1:($3/1e4) with linespoints title \"yy' stored\", "
       << "'' using 1:($4/1e4) with lines dashtype 2 title \"zz' Table II\", "
       << "'' using 1:($5/1e4) with lines dashtype 2 title \"yy' Table II\"\n";
    gp.close();
    const std::string cmd = "gnuplot '" + out_dir + "/fig5.gp' 2>&1";
    if (std::system(cmd.c_str()) != 0)
      std::fprintf(stderr, "report: gnuplot failed (fig5.png not written)\n");
  }
  const std::pair<const char*, const std::vector<PairTable>*> mosaics[] = {
      {"slices_zz.png", &zz0}, {"slices_yy.png", &yy0}};
  for (const auto& [name, tables] : mosaics) {
    if (tables->empty()) continue;
    Result<std::string> png = SliceMosaic(tables->front(), 64);
    if (!png.ok() || !WriteFile(out_dir + "/" + name, png.value())) {
      std::fprintf(stderr, "report: %s: %s\n", name,
                   png.ok() ? "cannot write the file" : png.status().ToString().c_str());
      return 1;
    }
  }
  std::printf("\nwrote %s/report.csv, fig5.png, slices_zz.png, slices_yy.png\n", out_dir.c_str());
  if (!ok) {
    std::fprintf(stderr,
                 "report: INVARIANT VIOLATED: some layout lost cells or a t = 0 layout "
                 "added cells\n");
    return 1;
  }
  return 0;
}

}  // namespace ctab
