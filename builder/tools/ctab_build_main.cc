// ctab-build: the builder's command-line tool. Dispatches to subcommands.
// (common/cli/dispatch.h: each command parses its own arguments).
#include <string>

#include "builder/tools/commands.h"
#include "common/cli/dispatch.h"

namespace ctab {
namespace {

const cli::Command kCommands[] = {
    {"build", "build a config's table (threads, processes, MPI)", RunBuild},
    {"shard", "compute one shard of a build into a shard file", RunShard},
    {"merge", "merge a complete set of shard files into the table", RunMerge},
    {"report", "every layout and threshold: Table III, Fig. 5", RunReport},
    {"verify", "measure a table against the exact model", RunVerify},
    {"exact", "answer queries with the exact model (no table)", RunExact},
    {"batch", "build every table of a manifest, incrementally", RunBatchCommand},
    {"catalogue", "print the catalogue of a batch directory", RunCatalogue},
    {"keygen", "make an Ed25519 key pair to sign table versions", RunKeygen},
    {"sign", "sign a table as version N of a cell (TABLE.sig)", RunSign},
#ifdef CTAB_WITH_DDS_PUBLISH
    {"publish", "publish a table version to the servers over DDS", RunPublish},
#endif
};

}  // namespace
}  // namespace ctab

int main(int argc, char** argv) {
  return ctab::cli::RunCommands("ctab-build", "The collision-table builder's tool.",
                                std::string("ctab-build ") + CTAB_VERSION_STRING, ctab::kCommands,
                                argc, argv);
}
