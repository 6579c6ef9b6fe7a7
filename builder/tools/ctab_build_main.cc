// ctab-build: the builder's command-line tool. Dispatches to subcommands.
#include <cstdio>
#include <cstring>
#include <iterator>

#include "builder/tools/commands.h"

namespace ctab {
namespace {

const Command kCommands[] = {
    // {"name", "summary", RunName},
    {"build", "build the table of a cell config (threads, processes or MPI)", RunBuild},
    {"shard", "compute one shard of a build into a shard file", RunShard},
    {"merge", "merge a complete set of shard files into the table", RunMerge},
    {"report", "build every layout and threshold; Table III / Fig. 5 analog", RunReport},
    {"verify", "measure a table against the exact model (FN must be 0)", RunVerify},
    {"exact", "answer queries with the exact collision check (no table)", RunExact},
    {"batch", "build every cell and variant of a manifest, incrementally", RunBatchCommand},
    {"catalogue", "print the catalogue of a batch directory", RunCatalogue},
    {"keygen", "make an Ed25519 key pair for signing table versions", RunKeygen},
    {"sign", "sign a table file as version N of a cell (TABLE.sig)", RunSign},
#ifdef CTAB_WITH_DDS_PUBLISH
    {"publish", "publish a table version to the cell servers over DDS", RunPublish},
#endif
    {nullptr, nullptr, nullptr},
};

void PrintUsage(FILE* out) {
  std::fprintf(out,
               "usage: ctab-build COMMAND [ARGS...]\n"
               "       ctab-build COMMAND --help\n\ncommands:\n");
  for (const Command& c : kCommands) {
    if (c.name != nullptr) std::fprintf(out, "  %-9s %s\n", c.name, c.summary);
  }
}

}  // namespace
}  // namespace ctab

int main(int argc, char** argv) {
  using ctab::kCommands;
  if (argc < 2) {
    ctab::PrintUsage(stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    ctab::PrintUsage(stdout);
    return 0;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::printf("ctab-build %s\n", CTAB_VERSION_STRING);
    return 0;
  }
  for (const ctab::Command& c : kCommands) {
    if (c.name != nullptr && std::strcmp(c.name, argv[1]) == 0) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "ctab-build: unknown command '%s'\n\n", argv[1]);
  ctab::PrintUsage(stderr);
  return 2;
}
