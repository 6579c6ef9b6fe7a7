// ctab: the runtime's command-line tool. Dispatches to subcommands.
//
// The top level (CLI11, common/cli) knows the commands' names for --help,
// --version and its errors; each command parses its own arguments (and its
// --help) with common/cli, so `ctab COMMAND ARGS...` reads ARGS exactly as a
// standalone binary of that command would (ctab-serve is `ctab serve`).
#include <cstdio>
#include <string>
#include <vector>

#include "common/cli/cli.h"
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
}  // namespace ctab::cli

int main(int argc, char** argv) {
  using ctab::cli::Command;
  using ctab::cli::kCommands;
  auto app = ctab::cli::MakeApp("ctab", "The collision-table runtime's tool.");
  app->set_version_flag("--version", std::string("ctab ") + CTAB_VERSION_STRING,
                        "print the version and exit");
  // At most one command; none is refused below (an unknown one is an
  // unexpected argument, named in Parse's error).
  app->require_subcommand(0, 1);
  app->footer("Run 'ctab COMMAND --help' for a command's options.");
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
      if (help_topic == c.name) return ctab::cli::RunCommand(c, {"--help"});
    }
    if (!help_topic.empty()) {
      std::fprintf(stderr, "ctab: no command '%s'\nRun 'ctab --help' for the commands.\n",
                   help_topic.c_str());
      return ctab::cli::kExitUsage;
    }
    // app->help() would be help's own now that it is the parsed command.
    std::fputs(app->get_formatter()->make_help(app.get(), "ctab", CLI::AppFormatMode::Normal).c_str(),
               stdout);
    return ctab::cli::kExitOk;
  }
  for (const Command& c : kCommands) {
    const CLI::App* sub = app->get_subcommand(c.name);
    if (sub->parsed()) return ctab::cli::RunCommand(c, sub->remaining());
  }
  std::fprintf(stderr, "ctab: a command is required\n\n%s", app->help().c_str());
  return ctab::cli::kExitUsage;
}
