// ctab-build catalogue DIR [--json | --csv]: what a batch directory holds
// (builder/batch/catalogue.h), as an aligned table or the raw files.
#include <cstdio>
#include <optional>
#include <string>

#include "builder/batch/catalogue.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"

namespace ctab {

int RunCatalogue(int argc, char** argv) {
  std::string dir;
  enum class Form { kTable, kJson, kCsv };
  bool json = false, csv = false;
  auto app = cli::MakeApp(
      "ctab-build catalogue",
      "Prints the catalogue `ctab-build batch` wrote in DIR: one row per cell and\n"
      "variant (key, bytes, layout, threshold, build time, verify result, false\n"
      "negatives, false-alarm rate, file).");
  app->add_option("DIR", dir, "the batch's output directory")->required();
  CLI::Option* json_flag = app->add_flag("--json", json, "print catalogue.json");
  app->add_flag("--csv", csv, "print catalogue.csv")->excludes(json_flag);
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;
  const Form form = json ? Form::kJson : csv ? Form::kCsv : Form::kTable;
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
