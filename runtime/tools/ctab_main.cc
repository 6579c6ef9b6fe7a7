// ctab: the runtime's command-line tool. Dispatches to subcommands.
// (common/cli/dispatch.h: each command parses its own arguments).
#include <string>

#include "common/cli/dispatch.h"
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
};

}  // namespace
}  // namespace ctab::cli

int main(int argc, char** argv) {
  return ctab::cli::RunCommands("ctab", "The collision-table runtime's tool.",
                                std::string("ctab ") + CTAB_VERSION_STRING, ctab::cli::kCommands,
                                argc, argv);
}
