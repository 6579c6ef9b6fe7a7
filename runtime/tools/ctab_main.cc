// ctab: the runtime's command-line tool. Dispatches to subcommands.
#include <cstdio>
#include <cstring>

#include "runtime/tools/commands.h"

namespace ctab::cli {
namespace {

const Command kCommands[] = {
    {"query", "answer text queries (docs/cell-model.md Section 5) from a table", RunQuery},
    {"info", "describe a table: cell, robots, grid, layouts, sections, hashes", RunInfo},
#ifdef CTAB_WITH_DDS_SERVE
    {"serve", "answer collision queries for a cell over DDS (live table versions)", RunServe},
    {"ask", "ask a running ctab serve the queries of ctab query, over DDS", RunAsk},
#endif
    {nullptr, nullptr, nullptr},
};

void PrintUsage(FILE* out) {
  std::fprintf(out,
               "usage: ctab COMMAND [ARGS...]\n"
               "       ctab COMMAND --help\n\ncommands:\n");
  for (const Command& c : kCommands) {
    if (c.name != nullptr) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
  }
}

}  // namespace
}  // namespace ctab::cli

int main(int argc, char** argv) {
  using ctab::cli::kCommands;
  if (argc < 2) {
    ctab::cli::PrintUsage(stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    ctab::cli::PrintUsage(stdout);
    return 0;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::printf("ctab %s\n", CTAB_VERSION_STRING);
    return 0;
  }
  for (const ctab::cli::Command& c : kCommands) {
    if (c.name != nullptr && std::strcmp(c.name, argv[1]) == 0) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "ctab: unknown command '%s'\n\n", argv[1]);
  ctab::cli::PrintUsage(stderr);
  return 2;
}
