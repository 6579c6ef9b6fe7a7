// ctab-build catalogue DIR [--json | --csv]: what a batch directory holds
// (builder/batch/catalogue.h), as an aligned table or the raw files.
#include <cstdio>
#include <string>

#include "builder/batch/catalogue.h"
#include "builder/tools/commands.h"

namespace ctab {
namespace {

constexpr const char* kUsage =
    "usage: ctab-build catalogue DIR [--json | --csv]\n\n"
    "Prints the catalogue `ctab-build batch` wrote in DIR: one row per cell and\n"
    "variant (key, bytes, layout, threshold, build time, verify result, false\n"
    "negatives, false-alarm rate, file); --json or --csv print it in that form.\n";

}  // namespace

int RunCatalogue(int argc, char** argv) {
  std::string dir;
  enum class Form { kTable, kJson, kCsv } form = Form::kTable;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--json") {
      form = Form::kJson;
    } else if (a == "--csv") {
      form = Form::kCsv;
    } else if (!a.empty() && a[0] != '-' && dir.empty()) {
      dir = a;
    } else {
      std::fprintf(stderr, "ctab-build catalogue: unexpected argument '%s'\n\n%s", a.c_str(),
                   kUsage);
      return 2;
    }
  }
  if (dir.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  Result<Catalogue> c = ReadCatalogue(dir);
  if (!c.ok()) {
    std::fprintf(stderr, "ctab-build catalogue: %s\n", c.status().message().c_str());
    return 1;
  }
  const std::string text = form == Form::kJson  ? CatalogueToJson(c.value())
                           : form == Form::kCsv ? CatalogueToCsv(c.value())
                                                : FormatCatalogue(c.value());
  std::fputs(text.c_str(), stdout);
  return 0;
}

}  // namespace ctab
