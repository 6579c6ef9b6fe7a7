// ctab-build sign TABLE --key KEY --cell NAME --version N [--model-change]
//                  [--out SIG]
//
// Signs a table file at rest as version N of cell NAME: a detached
// signature file (default TABLE.sig) that `ctab-build publish --signature`
// sends with the version, `ctab serve --trust` checks, and `ctab info
// --trust` shows. The key stays where the signing happens; only the table
// and its signature travel.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "builder/tools/commands.h"
#include "builder/tools/table_signing.h"
#include "common/trust/signature_file.h"

namespace ctab {

namespace {

void SignUsage(FILE* out) {
  std::fprintf(out,
               "usage: ctab-build sign TABLE --key KEY --cell NAME --version N\n"
               "                       [--model-change] [--out SIG]\n"
               "Signs TABLE (its cell, version N, its config hash and a BLAKE2b-256 digest of\n"
               "the file) with the private key KEY and writes the signature to SIG (default\n"
               "TABLE.sig). --model-change: the table may replace a table of another cell\n"
               "model on servers with --trust (a new config, robots moved, another grid).\n");
}

bool ParseU64(const char* s, uint64_t* out) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0 || s[0] == '-' || s[0] == '+') return false;
  *out = v;
  return true;
}

}  // namespace

int RunSign(int argc, char** argv) {
  std::string table, key, cell, out;
  uint64_t version = 0;
  bool have_version = false, model_change = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      SignUsage(stdout);
      return 0;
    } else if (a == "--key" && has_value) {
      key = argv[++i];
    } else if (a == "--cell" && has_value) {
      cell = argv[++i];
    } else if (a == "--version" && has_value) {
      if (!ParseU64(argv[++i], &version) || version == 0) {
        std::fprintf(stderr, "sign: bad --version '%s' (a positive integer)\n", argv[i]);
        return 2;
      }
      have_version = true;
    } else if (a == "--out" && has_value) {
      out = argv[++i];
    } else if (a == "--model-change") {
      model_change = true;
    } else if (!a.empty() && a[0] != '-' && table.empty()) {
      table = a;
    } else {
      std::fprintf(stderr, "sign: unexpected argument '%s'\n", a.c_str());
      SignUsage(stderr);
      return 2;
    }
  }
  if (table.empty() || key.empty() || cell.empty() || !have_version) {
    SignUsage(stderr);
    return 2;
  }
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
