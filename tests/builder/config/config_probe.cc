// What the config loader says, for schema_test.py (which holds the schema
// side: python3-jsonschema):
//
//   config_probe keys            every key path the loader accepts, one a line
//   config_probe parse NAME      the YAML on standard input, as ParseCellConfig
//                                (NAME names it in messages)
//   config_probe load FILE       FILE, as LoadCellConfig
//
// parse and load print "ok <config hash, 16 hex digits>" and exit 0, or
// "error <message>" and exit 1. Usage errors exit 2.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <iterator>
#include <string>

#include "builder/config/cell_config.h"

namespace {

int Report(const ctab::Result<ctab::CellConfig>& r) {
  if (!r.ok()) {
    std::printf("error %s\n", r.status().message().c_str());
    return 1;
  }
  std::printf("ok %016" PRIx64 "\n", ctab::ConfigHash(*r));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "keys") == 0) {
    for (const std::string& k : ctab::AcceptedConfigKeys()) std::printf("%s\n", k.c_str());
    return 0;
  }
  if (argc == 3 && std::strcmp(argv[1], "parse") == 0) {
    const std::string text((std::istreambuf_iterator<char>(std::cin)),
                           std::istreambuf_iterator<char>());
    return Report(ctab::ParseCellConfig(text, argv[2]));
  }
  if (argc == 3 && std::strcmp(argv[1], "load") == 0) {
    return Report(ctab::LoadCellConfig(argv[2]));
  }
  std::fprintf(stderr, "usage: config_probe keys | parse NAME < yaml | load FILE\n");
  return 2;
}
