// ctab info TABLE: what a table holds, after full verification: cell,
// robots and workspaces, grid, per pair the layout, split axes, fold, node
// and payload counts and section sizes, the format version, content hash,
// builder version and build time.
//
// --trust FILE|DIR [--signature SIG]: also checks the table's detached
// signature (default TABLE.sig) against those keys and prints the signer
// and `signature: valid | invalid | none` (exit status 1 unless valid).
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>

#include "common/cli/cli.h"
#include "common/format/table_format.h"
#include "common/trust/field_lines.h"
#include "common/trust/sign_verify.h"
#include "common/trust/trusted_keys.h"
#include "ctab/ctab.h"
#include "runtime/src/table.h"
#include "runtime/tools/commands.h"

namespace ctab::cli {
namespace {

namespace fmt = ::ctab::format;

const char* const kAxisNames[6] = {"x", "y", "z", "x'", "y'", "z'"};

const char* KindName(uint32_t kind) {
  switch (kind) {
    case fmt::kSecMeta: return "meta";
    case fmt::kSecCodes: return "codes";
    case fmt::kSecLevels: return "levels";
    case fmt::kSecIntervalOffsets: return "interval_offsets";
    case fmt::kSecIntervals: return "intervals";
    case fmt::kSecSliceIds: return "slice_ids";
    case fmt::kSecSlices: return "slices";
    case fmt::kSecBuildInfo: return "build_info";
    case fmt::kSecRowSlices: return "row_slices";
    case fmt::kSecBoundaryCells: return "boundary_cells";
    case fmt::kSecModel: return "model";
    case fmt::kSecCellBounds: return "cell_bounds";
    default: return "unknown";
  }
}

std::string Features(uint64_t req) {
  std::string s;
  auto add = [&](uint64_t bit, const char* name) {
    if (req & bit) s += s.empty() ? name : std::string(", ") + name;
  };
  add(fmt::kReqLayout6D, "layout-6d");
  add(fmt::kReqLayout5D, "layout-5d");
  add(fmt::kReqLayout4D, "layout-4d");
  add(fmt::kReqSymmetryFold, "symmetry-fold");
  add(fmt::kReqThreeValued, "three-valued");
  return s.empty() ? "none" : s;
}

}  // namespace

int RunInfo(int argc, char** argv) {
  std::string path, trust_path, signature_path;
  auto app = MakeApp("ctab info",
                     "Opens and fully verifies TABLE, then prints its cell, robots, workspaces,\n"
                     "grid, per-pair layout, split axes, fold and section sizes, the format\n"
                     "version, content hash, builder version and build time.");
  app->add_option("TABLE", path, "the table (.ctab)")->required();
  CLI::Option* trust =
      app->add_option("--trust", trust_path,
                      "also check the signature against the public keys in FILE or DIR/*.pub; "
                      "prints the signer and 'signature: valid', 'invalid' or 'none', and exits 1 "
                      "unless it is valid")
          ->type_name("FILE|DIR");
  app->add_option("--signature", signature_path, "the signature file (default TABLE.sig)")
      ->type_name("SIG")
      ->needs(trust);
  if (auto rc = Parse(*app, argc, argv)) return *rc;
  std::unique_ptr<trust::TrustedKeys> trusted;
  if (!trust_path.empty()) {
    auto keys = trust::TrustedKeys::Load(trust_path);
    if (!keys.ok()) {
      std::fprintf(stderr, "ctab info: --trust %s\n", keys.status().message().c_str());
      return kExitUsage;
    }
    trusted = std::make_unique<trust::TrustedKeys>(std::move(*keys));
  }
  std::unique_ptr<rt::Table> table;
  std::string detail;
  const int rc = rt::Table::OpenFile(path, &table, &detail);
  if (rc != 0) {
    std::fprintf(stderr, "ctab info: %s: %s\n", ctab_strerror(rc), detail.c_str());
    return kExitFailure;
  }
  const rt::TableView& v = table->view();
  char when[64] = "?";
  const std::time_t bt = static_cast<std::time_t>(v.build_time_unix);
  std::tm tm{};
  if (gmtime_r(&bt, &tm) != nullptr) std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);

  std::printf("table:           %s\n", path.c_str());
  std::printf("format version:  %u\n", v.format_version);
  std::printf("features:        required 0x%llx (%s), optional 0x%llx\n",
              static_cast<unsigned long long>(v.required_features),
              Features(v.required_features).c_str(),
              static_cast<unsigned long long>(v.optional_features));
  std::printf("content hash:    %016llx\n", static_cast<unsigned long long>(v.content_hash));
  std::printf("config hash:     %016llx\n", static_cast<unsigned long long>(v.config_hash));
  std::printf("builder version: %s\n", v.builder_version.c_str());
  std::printf("build time:      %s (unix %lld)\n", when, static_cast<long long>(v.build_time_unix));
  std::printf("file size:       %llu bytes%s\n", static_cast<unsigned long long>(v.file_size),
              table->mapped() ? " (mapped)" : "");
  std::printf("cell:            %s\n", v.cell.c_str());
  std::printf("grid:            %u x %u x %u cells per robot\n", v.grid[0], v.grid[1], v.grid[2]);
  std::printf("threshold:       %u\n", v.threshold);
  std::printf("robots:          %zu\n", v.robots.size());
  for (size_t r = 0; r < v.robots.size(); ++r) {
    const rt::RobotView& rb = v.robots[r];
    std::printf("  %zu %-10s workspace x [%g, %g] y [%g, %g] z [%g, %g]  cell %.4g x %.4g x %.4g m\n",
                r, rb.name.c_str(), rb.workspace_min[0], rb.workspace_max[0], rb.workspace_min[1],
                rb.workspace_max[1], rb.workspace_min[2], rb.workspace_max[2],
                rb.axis[0].cell_size(), rb.axis[1].cell_size(), rb.axis[2].cell_size());
  }
  std::printf("pairs:           %zu\n", v.pairs.size());
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    const rt::PairView& p = v.pairs[k];
    std::string split;
    if (p.split0 >= 0) split += kAxisNames[p.split0];
    if (p.split1 >= 0) split += kAxisNames[p.split1];
    std::printf("  pair %zu: %s-%s  layout %dd  split %s  fold %s  axis cells %u %u %u %u %u %u\n",
                k, v.robots[p.robot_a].name.c_str(), v.robots[p.robot_b].name.c_str(), p.dims,
                split.empty() ? "-" : split.c_str(), p.folded ? "y (a.y >= n/2 reflected)" : "no",
                p.axis_cells[0], p.axis_cells[1], p.axis_cells[2], p.axis_cells[3],
                p.axis_cells[4], p.axis_cells[5]);
    std::printf("          nodes %u", p.n);
    if (p.dims == 5) std::printf("  intervals %llu", static_cast<unsigned long long>(p.interval_count));
    if (p.dims == 4) {
      std::printf("  slices %llu (%u x %u cells; %llu row-coded, %llu bitmaps)",
                  static_cast<unsigned long long>(p.slice_count), p.slice_rows, p.slice_cols,
                  static_cast<unsigned long long>(p.row_slice_count),
                  static_cast<unsigned long long>(p.slice_count - p.row_slice_count));
    }
    std::printf("  colliding cells %llu", static_cast<unsigned long long>(p.colliding_cells));
    if (p.dims == 4) {
      std::printf("  added by clustering %llu",
                  static_cast<unsigned long long>(p.cells_added_by_clustering));
    }
    std::printf("\n          bytes:");
    uint64_t total = 0;
    for (const rt::SectionInfo& s : v.sections) {
      if (s.pair != k) continue;
      std::printf(" %s %llu", KindName(s.kind), static_cast<unsigned long long>(s.size));
      total += s.size;
    }
    std::printf("  (total %llu)\n", static_cast<unsigned long long>(total));
    // What open built beside the mapped file (pair_bitmap.h,
    // pair_directory.h): the memory a controller must budget for.
    const auto u = [](uint64_t x) { return static_cast<unsigned long long>(x); };
    std::printf("          in memory:");
    if (!p.bitmap.empty()) {
      std::printf(" bitmap %llu", u(p.bitmap.size() * 8));
      if (!p.summary.empty()) {
        std::printf("  summary %llu (blocks of %llu cells)", u(p.summary.size() * 8),
                    u(uint64_t{1} << p.summary_shift));
      }
    } else {
      std::printf(" bitmap none");
    }
    std::printf("  directory %llu\n", u(p.dir.size() * sizeof(p.dir[0])));
    if (v.three_valued) {
      // The colliding set's sections carry pair index P + k.
      const rt::PairView& c = v.colliding[k];
      uint64_t bytes = 0;
      for (const rt::SectionInfo& s : v.sections) {
        if (s.pair == v.pairs.size() + k || (s.kind == fmt::kSecBoundaryCells && s.pair == k)) {
          bytes += s.size;
        }
      }
      std::printf("          three-valued: colliding %llu cells (%u nodes, %llu bytes), boundary "
                  "%llu cells\n",
                  u(c.colliding_cells), c.n, u(bytes),
                  u(p.colliding_cells >= c.colliding_cells ? p.colliding_cells - c.colliding_cells
                                                          : 0));
    }
  }
  if (v.three_valued) {
    // The exact model the boundary cells are answered with (MODEL section).
    std::printf("model:           delta3, pairs %s\n", v.model.pairs_auto ? "auto" : "listed");
    for (size_t r = 0; r < v.model.robots.size(); ++r) {
      const ModelRobot& m = v.model.robots[r];
      std::printf("  %zu %-10s base_radius %g upper_arm %g lower_arm %g plate_radius %g "
                  "lower_arm_width %g rod_radius %g\n",
                  r, v.robots[r].name.c_str(), m.base_radius, m.upper_arm, m.lower_arm,
                  m.plate_radius, m.lower_arm_width, m.rod_radius);
      std::printf("    mount position [%g, %g, %g] yaw %g rad  tools %zu\n", m.position[0],
                  m.position[1], m.position[2], m.yaw, m.tools.size());
      for (const ModelTool& t : m.tools) {
        std::printf("    tool center [%g, %g, %g] half extents [%g, %g, %g]\n", t.center[0],
                    t.center[1], t.center[2], t.half_extents[0], t.half_extents[1],
                    t.half_extents[2]);
      }
    }
    for (const auto& lp : v.model.listed_pairs) {
      std::printf("  listed pair %s-%s\n", v.robots[lp[0]].name.c_str(), v.robots[lp[1]].name.c_str());
    }
    if (v.cell_bounds.empty()) {
      std::printf("cell bounds:     none (the exact check tests every body pair)\n");
    } else {
      std::printf("cell bounds:     per robot cell and body, byte grid step [%.4g, %.4g, %.4g] m\n",
                  v.cell_bounds_step[0], v.cell_bounds_step[1], v.cell_bounds_step[2]);
    }
  }
  std::printf("sections:        %zu\n", v.sections.size());
  for (const rt::SectionInfo& s : v.sections) {
    std::printf("  %-16s %-6s offset %10llu  size %10llu  xxh64 %016llx\n", KindName(s.kind),
                s.pair == fmt::kGlobalSection ? "global" : ("pair " + std::to_string(s.pair)).c_str(),
                static_cast<unsigned long long>(s.offset), static_cast<unsigned long long>(s.size),
                static_cast<unsigned long long>(s.checksum));
  }
  if (trusted == nullptr) return kExitOk;

  // The signature, over the file's bytes as read now (the digest covers
  // every byte; the cell and config hash are the opened table's).
  if (signature_path.empty()) signature_path = trust::DefaultSignaturePath(path);
  std::printf("signature file:  %s\n", signature_path.c_str());
  trust::SignatureCheck c;
  std::error_code ec;
  auto text = trust::ReadBoundedFile(signature_path, trust::kMaxSignatureFileBytes);
  if (!std::filesystem::exists(signature_path, ec)) {
    c.reason = "no " + signature_path;
  } else if (!text.ok()) {
    c.state = trust::SignatureState::kInvalid;
    c.reason = text.status().message();
  } else {
    auto bytes = trust::ReadBoundedFile(path, v.file_size);
    if (!bytes.ok()) {
      std::fprintf(stderr, "ctab info: %s\n", bytes.status().message().c_str());
      return kExitFailure;
    }
    c = trust::VerifyTableSignature(*trusted, *text, bytes->data(), bytes->size(),
                                    {v.cell, std::nullopt, v.config_hash});
  }
  if (c.parsed) {
    const trust::Statement& st = c.signature.statement;
    std::printf("signer:          %s%s\n", trust::KeyIdHex(st.key_id).c_str(),
                c.signer != nullptr ? (" (" + c.signer->comment + ", trusted)").c_str()
                                    : " (not trusted)");
    std::printf("signed as:       cell %s version %llu config hash %016llx model change %s\n",
                st.cell.c_str(), static_cast<unsigned long long>(st.version),
                static_cast<unsigned long long>(st.config_hash), st.model_change ? "yes" : "no");
  }
  std::printf("signature:       %s%s\n", trust::SignatureStateName(c.state),
              c.valid() ? "" : (" (" + c.reason + ")").c_str());
  return c.valid() ? kExitOk : kExitFailure;
}

}  // namespace ctab::cli
