// ctab-build: the builder's command-line tool. Dispatches to subcommands.
//
// The top level (CLI11, common/cli) knows the commands' names for --help,
// --version and its errors; each command parses its own arguments (and its
// --help) with common/cli, so `ctab-build COMMAND ARGS...` hands ARGS to the
// command exactly as given (mpirun's argv included).
#include <cstdio>
#include <string>
#include <vector>

#include "builder/tools/commands.h"
#include "common/cli/cli.h"

namespace ctab {
namespace {

const Command kCommands[] = {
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

// Runs c with the arguments its subcommand collected (argv[0] its name).
int RunCommand(const Command& c, const std::vector<std::string>& args) {
  std::vector<std::string> strings = {c.name};
  strings.insert(strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  return c.run(static_cast<int>(strings.size()), argv.data());
}

}  // namespace
}  // namespace ctab

int main(int argc, char** argv) {
  using ctab::Command;
  using ctab::kCommands;
  auto app = ctab::cli::MakeApp("ctab-build", "The collision-table builder's tool.");
  app->set_version_flag("--version", std::string("ctab-build ") + CTAB_VERSION_STRING,
                        "print the version and exit");
  // At most one: none is reported below, an unknown name by CLI11 as an
  // argument it did not expect (named).
  app->require_subcommand(0, 1);
  app->footer("Run 'ctab-build COMMAND --help' for a command's options.");
  for (const Command& c : kCommands) {
    CLI::App* sub = app->add_subcommand(c.name, c.summary);
    // Everything after the name goes to the command, --help included.
    sub->set_help_flag();
    sub->prefix_command();
  }
  std::string help_topic;
  CLI::App* help = app->add_subcommand("help", "list the commands, or show COMMAND's options");
  help->add_option("COMMAND", help_topic, "a command");
  if (auto rc = ctab::cli::Parse(*app, argc, argv)) return *rc;

  if (help->parsed()) {
    for (const Command& c : kCommands) {
      if (help_topic == c.name) return ctab::RunCommand(c, {"--help"});
    }
    if (!help_topic.empty()) {
      std::fprintf(stderr,
                   "ctab-build: no command '%s'\nRun 'ctab-build --help' for the commands.\n",
                   help_topic.c_str());
      return ctab::cli::kExitUsage;
    }
    // app->help() would be help's own now that it is the parsed command.
    const std::string listing =
        app->get_formatter()->make_help(app.get(), "ctab-build", CLI::AppFormatMode::Normal);
    std::fputs(listing.c_str(), stdout);
    return ctab::cli::kExitOk;
  }
  for (const Command& c : kCommands) {
    const CLI::App* sub = app->get_subcommand(c.name);
    if (sub->parsed()) return ctab::RunCommand(c, sub->remaining());
  }
  std::fprintf(stderr, "ctab-build: missing COMMAND\nRun 'ctab-build --help' for the commands.\n");
  return ctab::cli::kExitUsage;
}
