// ctab-build sign TABLE --key KEY --cell NAME --version N [--model-change]
//                  [--out SIG]
//
// Signs a table file at rest as version N of cell NAME: a detached
// signature file (default TABLE.sig) that `ctab-build publish --signature`
// sends with the version, `ctab serve --trust` checks, and `ctab info
// --trust` shows. The key stays where the signing happens; only the table
// and its signature travel.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "builder/tools/commands.h"
#include "common/cli/cli.h"
#include "builder/tools/table_signing.h"
#include "common/trust/signature_file.h"

namespace ctab {

int RunSign(int argc, char** argv) {
  std::string table, key, cell, out;
  uint64_t version = 0;
  bool model_change = false;
  auto app = cli::MakeApp(
      "ctab-build sign",
      "Signs TABLE (its cell, version N, its config hash and a BLAKE2b-256 digest of\n"
      "the file) with the private key KEY and writes the signature to SIG.");
  app->add_option("TABLE", table, "the table file (.ctab)")->required();
  app->add_option("--key", key, "the private key (ctab-build keygen)")
      ->required()
      ->type_name("KEY");
  cli::AddCell(*app, &cell)->required();
  cli::AddTableVersion(*app, &version, "the version number to sign the table as")->required();
  app->add_flag("--model-change", model_change,
                "the table may replace a table of another cell model on servers with --trust "
                "(a new config, robots moved, another grid)");
  cli::AddOutput(*app, &out, "SIG", "the signature file (default: TABLE.sig)");
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;
  std::ifstream in(table, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "sign: cannot read %s\n", table.c_str());
    return 1;
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto text = SignTableBytes(bytes, cell, version, model_change, key);
  if (!text.ok()) {
    std::fprintf(stderr, "sign: %s: %s\n", table.c_str(), text.status().message().c_str());
    return 1;
  }
  if (out.empty()) out = trust::DefaultSignaturePath(table);
  const Status s = WriteSignatureFile(out, *text);
  if (!s.ok()) {
    std::fprintf(stderr, "sign: %s\n", s.message().c_str());
    return 1;
  }
  std::fputs(text->c_str(), stdout);
  std::fprintf(stderr, "sign: wrote %s\n", out.c_str());
  return 0;
}

}  // namespace ctab
