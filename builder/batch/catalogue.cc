// The catalogue's JSON and CSV forms (catalogue.h). Written with
// JsonWriter; read back with yaml-cpp, which the builder already links:
// JSON is YAML 1.2's flow syntax, and every escape JsonQuote writes
// (quote, backslash, n, r, t and uXXXX after a backslash) means the same in
// a YAML double-quoted scalar. Every
// field read is checked (type, range, plain file names) so that a
// hand-edited catalogue cannot point a publish outside its directory.
#include "builder/batch/catalogue.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "builder/batch/json_writer.h"
#include "common/format/table_writer.h"

namespace ctab {
namespace {

constexpr char kFormatName[] = "ctab-catalogue";
constexpr int64_t kFormatVersion = 1;
constexpr size_t kMaxCatalogueBytes = size_t{64} << 20;

void WriteVerify(const VerifyFigures& v, JsonWriter* w) {
  w->BeginObject();
  w->Key("samples"), w->Uint(v.samples);
  w->Key("tp"), w->Uint(v.tp);
  w->Key("tn"), w->Uint(v.tn);
  w->Key("fp"), w->Uint(v.fp);
  w->Key("fn"), w->Uint(v.fn);
  w->Key("false_alarm_percent"), w->Double(v.false_alarm_percent);
  w->Key("boundary"), w->Uint(v.boundary);
  w->Key("boundary_fn"), w->Uint(v.boundary_fn);
  w->Key("motions"), w->Uint(v.motions);
  w->Key("motions_missed"), w->Uint(v.motions_missed);
  w->Key("false_negatives"), w->Uint(v.false_negatives());
  w->Key("pass"), w->Bool(v.pass);
  w->EndObject();
}

// Reads the members of a catalogue object, each checked.
class Reader {
 public:
  Reader(const YAML::Node& node, std::string where) : node_(node), where_(std::move(where)) {}

  Status Error(const std::string& key, const std::string& what) const {
    return Status::Corrupt(where_ + "." + key + ": " + what);
  }
  Status String(const char* key, std::string* out) const {
    const YAML::Node v = node_[key];
    if (!v || !v.IsScalar()) return Error(key, "missing or not a string");
    *out = v.Scalar();
    return Status::Ok();
  }
  Status FileName(const char* key, std::string* out) const {
    CTAB_RETURN_IF_ERROR(String(key, out));
    if (out->empty() || *out == "." || *out == ".." || out->find('/') != std::string::npos ||
        out->find('\0') != std::string::npos) {
      return Error(key, "must be a file name inside the catalogue's directory");
    }
    return Status::Ok();
  }
  Status Uint(const char* key, uint64_t max, uint64_t* out) const {
    std::string text;
    CTAB_RETURN_IF_ERROR(String(key, &text));
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty() || *out > max) {
      return Error(key, "must be an integer in 0.." + std::to_string(max));
    }
    return Status::Ok();
  }
  Status Int(const char* key, int64_t* out) const {
    std::string text;
    CTAB_RETURN_IF_ERROR(String(key, &text));
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
      return Error(key, "must be an integer");
    }
    return Status::Ok();
  }
  Status Double(const char* key, double* out) const {
    std::string text;
    CTAB_RETURN_IF_ERROR(String(key, &text));
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
    if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(*out)) {
      return Error(key, "must be a finite number");
    }
    return Status::Ok();
  }
  Status Bool(const char* key, bool* out) const {
    std::string text;
    CTAB_RETURN_IF_ERROR(String(key, &text));
    if (text != "true" && text != "false") return Error(key, "must be true or false");
    *out = text == "true";
    return Status::Ok();
  }

 private:
  YAML::Node node_;
  std::string where_;
};

Status ReadVerify(const YAML::Node& n, const std::string& where, VerifyFigures* v) {
  if (!n.IsMap()) return Status::Corrupt(where + ": must be an object or null");
  Reader r(n, where);
  constexpr uint64_t kMax = UINT64_MAX;
  CTAB_RETURN_IF_ERROR(r.Uint("samples", kMax, &v->samples));
  CTAB_RETURN_IF_ERROR(r.Uint("tp", kMax, &v->tp));
  CTAB_RETURN_IF_ERROR(r.Uint("tn", kMax, &v->tn));
  CTAB_RETURN_IF_ERROR(r.Uint("fp", kMax, &v->fp));
  CTAB_RETURN_IF_ERROR(r.Uint("fn", kMax, &v->fn));
  CTAB_RETURN_IF_ERROR(r.Double("false_alarm_percent", &v->false_alarm_percent));
  CTAB_RETURN_IF_ERROR(r.Uint("boundary", kMax, &v->boundary));
  CTAB_RETURN_IF_ERROR(r.Uint("boundary_fn", kMax, &v->boundary_fn));
  CTAB_RETURN_IF_ERROR(r.Uint("motions", kMax, &v->motions));
  CTAB_RETURN_IF_ERROR(r.Uint("motions_missed", kMax, &v->motions_missed));
  CTAB_RETURN_IF_ERROR(r.Bool("pass", &v->pass));
  return Status::Ok();
}

Status ReadEntry(const YAML::Node& n, const std::string& where, CatalogueEntry* e) {
  if (!n.IsMap()) return Status::Corrupt(where + ": must be an object");
  Reader r(n, where);
  CTAB_RETURN_IF_ERROR(r.String("cell", &e->cell));
  CTAB_RETURN_IF_ERROR(r.String("variant", &e->variant));
  CTAB_RETURN_IF_ERROR(r.String("key", &e->key));
  CTAB_RETURN_IF_ERROR(r.FileName("file", &e->file));
  CTAB_RETURN_IF_ERROR(r.FileName("config", &e->config));
  CTAB_RETURN_IF_ERROR(r.String("source", &e->source));
  CTAB_RETURN_IF_ERROR(r.Uint("bytes", UINT64_MAX, &e->bytes));
  CTAB_RETURN_IF_ERROR(r.String("layout", &e->layout));
  uint64_t threshold = 0;
  CTAB_RETURN_IF_ERROR(r.Uint("threshold", UINT32_MAX, &threshold));
  e->threshold = static_cast<uint32_t>(threshold);
  CTAB_RETURN_IF_ERROR(r.String("symmetry", &e->symmetry));
  CTAB_RETURN_IF_ERROR(r.String("config_hash", &e->config_hash));
  CTAB_RETURN_IF_ERROR(r.Double("build_seconds", &e->build_seconds));
  CTAB_RETURN_IF_ERROR(r.Int("build_time_unix", &e->build_time_unix));
  const YAML::Node v = n["verify"];
  if (v && !v.IsNull()) {
    VerifyFigures figures;
    CTAB_RETURN_IF_ERROR(ReadVerify(v, where + ".verify", &figures));
    e->verify = figures;
  }
  return Status::Ok();
}

// RFC 4180: a field with a comma, quote or line break is quoted, quotes doubled.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    out += c;
    if (c == '"') out += '"';
  }
  return out + "\"";
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

Result<const CatalogueEntry*> Catalogue::Find(const std::string& cell,
                                              const std::string& variant) const {
  std::vector<const CatalogueEntry*> of_cell;
  for (const CatalogueEntry& e : tables) {
    if (e.cell == cell) of_cell.push_back(&e);
  }
  std::string variants;
  for (const CatalogueEntry* e : of_cell) variants += (variants.empty() ? "" : ", ") + e->variant;
  if (of_cell.empty()) {
    std::string cells;
    for (const CatalogueEntry& e : tables) {
      if (cells.find(e.cell) == std::string::npos) cells += (cells.empty() ? "" : ", ") + e.cell;
    }
    return Status::NotFound("no cell '" + cell + "' in the catalogue (cells: " + cells + ")");
  }
  if (variant.empty()) {
    if (of_cell.size() == 1) return of_cell[0];
    return Status::InvalidArgument("cell '" + cell + "' has " + std::to_string(of_cell.size()) +
                                   " variants (" + variants + "): choose one with --variant");
  }
  for (const CatalogueEntry* e : of_cell) {
    if (e->variant == variant) return e;
  }
  return Status::NotFound("cell '" + cell + "' has no variant '" + variant +
                          "' (variants: " + variants + ")");
}

std::string CatalogueToJson(const Catalogue& c) {
  JsonWriter w;
  w.BeginObject();
  w.Key("format"), w.String(kFormatName);
  w.Key("version"), w.Int(kFormatVersion);
  w.Key("manifest"), w.String(c.manifest);
  w.Key("line"), w.String(c.line);
  w.Key("tables");
  w.BeginArray();
  for (const CatalogueEntry& e : c.tables) {
    w.BeginObject();
    w.Key("cell"), w.String(e.cell);
    w.Key("variant"), w.String(e.variant);
    w.Key("key"), w.String(e.key);
    w.Key("file"), w.String(e.file);
    w.Key("config"), w.String(e.config);
    w.Key("source"), w.String(e.source);
    w.Key("bytes"), w.Uint(e.bytes);
    w.Key("layout"), w.String(e.layout);
    w.Key("threshold"), w.Uint(e.threshold);
    w.Key("symmetry"), w.String(e.symmetry);
    w.Key("config_hash"), w.String(e.config_hash);
    w.Key("build_seconds"), w.Double(e.build_seconds);
    w.Key("build_time_unix"), w.Int(e.build_time_unix);
    w.Key("verify");
    if (e.verify) {
      WriteVerify(*e.verify, &w);
    } else {
      w.Null();
    }
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
  return w.text();
}

std::string CatalogueToCsv(const Catalogue& c) {
  std::string out =
      "cell,variant,key,file,bytes,layout,threshold,symmetry,build_seconds,build_time_unix,"
      "verify_samples,tp,tn,fp,fn,false_alarm_percent,boundary_fn,motions_missed,"
      "false_negatives,pass\n";
  for (const CatalogueEntry& e : c.tables) {
    std::vector<std::string> fields = {CsvField(e.cell),
                                       CsvField(e.variant),
                                       CsvField(e.key),
                                       CsvField(e.file),
                                       std::to_string(e.bytes),
                                       CsvField(e.layout),
                                       std::to_string(e.threshold),
                                       CsvField(e.symmetry),
                                       JsonNumber(e.build_seconds),
                                       std::to_string(e.build_time_unix)};
    if (e.verify) {
      const VerifyFigures& v = *e.verify;
      for (uint64_t n : {v.samples, v.tp, v.tn, v.fp, v.fn}) fields.push_back(std::to_string(n));
      fields.push_back(JsonNumber(v.false_alarm_percent));
      for (uint64_t n : {v.boundary_fn, v.motions_missed, v.false_negatives()}) {
        fields.push_back(std::to_string(n));
      }
      fields.push_back(v.pass ? "true" : "false");
    } else {
      fields.resize(fields.size() + 10);  // no verify: empty fields
    }
    for (size_t k = 0; k < fields.size(); ++k) {
      if (k > 0) out += ',';
      out += fields[k];
    }
    out += '\n';
  }
  return out;
}

Result<Catalogue> CatalogueFromJson(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return Status::Corrupt(source + ":" + std::to_string(e.mark.is_null() ? 1 : e.mark.line + 1) +
                           ": not valid JSON: " + e.msg);
  }
  try {
    if (!root.IsMap()) return Status::Corrupt(source + ": not a catalogue (no JSON object)");
    Reader top(root, source);
    std::string format;
    int64_t version = 0;
    CTAB_RETURN_IF_ERROR(top.String("format", &format));
    if (format != kFormatName) return Status::Corrupt(source + ": not a ctab catalogue");
    CTAB_RETURN_IF_ERROR(top.Int("version", &version));
    if (version != kFormatVersion) {
      return Status::Unsupported(source + ": catalogue version " + std::to_string(version) +
                                 " (this ctab-build reads " + std::to_string(kFormatVersion) + ")");
    }
    Catalogue c;
    CTAB_RETURN_IF_ERROR(top.String("manifest", &c.manifest));
    CTAB_RETURN_IF_ERROR(top.String("line", &c.line));
    const YAML::Node tables = root["tables"];
    if (!tables || !tables.IsSequence()) return Status::Corrupt(source + ".tables: not a list");
    for (size_t i = 0; i < tables.size(); ++i) {
      CatalogueEntry e;
      CTAB_RETURN_IF_ERROR(ReadEntry(tables[i], source + ".tables[" + std::to_string(i) + "]", &e));
      c.tables.push_back(std::move(e));
    }
    return c;
  } catch (const std::exception& e) {
    return Status::Corrupt(source + ": cannot read catalogue: " + e.what());
  }
}

Status WriteCatalogue(const Catalogue& catalogue, const std::string& dir) {
  const std::filesystem::path d(dir);
  CTAB_RETURN_IF_ERROR(
      WriteFileAtomically((d / kCatalogueCsv).string(), CatalogueToCsv(catalogue)));
  // The JSON last: it is what the next batch trusts.
  return WriteFileAtomically((d / kCatalogueJson).string(), CatalogueToJson(catalogue));
}

Result<Catalogue> ReadCatalogue(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / kCatalogueJson).string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": no catalogue (run `ctab-build batch` first)");
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > kMaxCatalogueBytes) return Status::Corrupt(path + ": too large");
  }
  if (in.bad()) return Status::IoError(path + ": read failed");
  return CatalogueFromJson(text, path);
}

std::string FormatCatalogue(const Catalogue& c) {
  std::vector<std::vector<std::string>> rows = {{"cell", "variant", "key", "bytes", "layout", "t",
                                                 "build_s", "verify", "FN", "FA %", "file"}};
  for (const CatalogueEntry& e : c.tables) {
    std::vector<std::string> r = {e.cell,
                                  e.variant,
                                  e.key,
                                  std::to_string(e.bytes),
                                  e.layout,
                                  std::to_string(e.threshold),
                                  Fixed(e.build_seconds, 2)};
    if (e.verify) {
      r.push_back(e.verify->pass ? "PASS" : "FAIL");
      r.push_back(std::to_string(e.verify->false_negatives()));
      r.push_back(Fixed(e.verify->false_alarm_percent, 3));
    } else {
      r.insert(r.end(), {"-", "-", "-"});
    }
    r.push_back(e.file);
    rows.push_back(std::move(r));
  }
  std::vector<size_t> width(rows[0].size(), 0);
  for (const auto& r : rows) {
    for (size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
  }
  std::string out;
  for (const auto& r : rows) {
    std::string line;
    for (size_t k = 0; k < r.size(); ++k) {
      std::string cell = r[k];
      if (k + 1 < r.size()) cell.resize(width[k], ' ');
      line += (k ? "  " : "") + cell;
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace ctab
