// The batch catalogue: what a batch output directory holds, one entry per
// manifest table (cell, variant), in DIR/catalogue.json with a CSV view in
// DIR/catalogue.csv; read back for incremental builds, `ctab-build
// catalogue` and `ctab-build publish --catalogue`.
//
// Invariant: both files are replaced atomically and together describe only
// tables that were completely written (the batch rewrites them after each
// table), so an interrupted batch leaves a catalogue of what it finished.
// Entries that share a key share one file.
#ifndef CTAB_BUILDER_BATCH_CATALOGUE_H_
#define CTAB_BUILDER_BATCH_CATALOGUE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace ctab {

inline constexpr char kCatalogueJson[] = "catalogue.json";
inline constexpr char kCatalogueCsv[] = "catalogue.csv";

// What `ctab-build verify` measured on the table.
struct VerifyFigures {
  uint64_t samples = 0;  // uniform queries
  uint64_t tp = 0, tn = 0, fp = 0, fn = 0;
  double false_alarm_percent = 0;  // FP / (FP + TN) on the uniform queries
  uint64_t boundary = 0, boundary_fn = 0;
  uint64_t motions = 0, motions_missed = 0;
  bool pass = false;  // no false negative and no missed motion anywhere
  // Every false negative: uniform, boundary and missed motions together.
  uint64_t false_negatives() const { return fn + boundary_fn + motions_missed; }
};

struct CatalogueEntry {
  std::string cell;
  std::string variant;
  std::string key;     // KeyText
  std::string file;    // table file, relative to the directory
  std::string config;  // the resolved config it was built from, relative
  std::string source;  // the manifest's config file (base or plain)
  uint64_t bytes = 0;
  std::string layout;  // "4d zz'", "5d z'", "6d"
  uint32_t threshold = 0;
  std::string symmetry;         // "auto" | "off"
  std::string config_hash;      // 16 hex digits
  double build_seconds = 0;     // wall time of its build
  int64_t build_time_unix = 0;  // what the table records
  std::optional<VerifyFigures> verify;
};

struct Catalogue {
  std::string manifest;                // the manifest the batch read
  std::string line;                    // its line name, may be empty
  std::vector<CatalogueEntry> tables;  // in manifest order

  // The entry of (cell, variant); with `variant` empty, the cell's only
  // entry. Errors name what exists.
  Result<const CatalogueEntry*> Find(const std::string& cell, const std::string& variant) const;
};

std::string CatalogueToJson(const Catalogue& catalogue);
std::string CatalogueToCsv(const Catalogue& catalogue);
// Parses what CatalogueToJson wrote (any valid JSON of that shape);
// `source` names it in messages.
Result<Catalogue> CatalogueFromJson(const std::string& text, const std::string& source);

// Writes DIR/catalogue.json and DIR/catalogue.csv, each atomically.
Status WriteCatalogue(const Catalogue& catalogue, const std::string& dir);
// Reads DIR/catalogue.json; kNotFound when there is none.
Result<Catalogue> ReadCatalogue(const std::string& dir);

// The catalogue as an aligned text table, one row per entry.
std::string FormatCatalogue(const Catalogue& catalogue);

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_CATALOGUE_H_
