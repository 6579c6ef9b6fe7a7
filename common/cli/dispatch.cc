#include "common/cli/dispatch.h"

#include <cstdio>
#include <vector>

#include "common/cli/cli.h"

namespace ctab::cli {
namespace {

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

int RunCommands(const std::string& program, const std::string& description,
                const std::string& version, std::span<const Command> commands, int argc,
                char** argv) {
  auto app = MakeApp(program, description);
  app->set_version_flag("--version", version, "print the version and exit");
  // At most one command; none is refused below (an unknown one is an
  // unexpected argument, named in Parse's error).
  app->require_subcommand(0, 1);
  app->footer("Run '" + program + " COMMAND --help' for a command's options.");
  for (const Command& c : commands) {
    CLI::App* sub = app->add_subcommand(c.name, c.summary);
    // Everything after the name goes to the command, --help included.
    sub->set_help_flag();
    sub->prefix_command();
  }
  std::string help_topic;
  CLI::App* help = app->add_subcommand("help", "list the commands, or show COMMAND's options");
  help->add_option("COMMAND", help_topic, "a command");
  if (auto rc = Parse(*app, argc, argv)) return *rc;

  if (help->parsed()) {
    for (const Command& c : commands) {
      if (help_topic == c.name) return RunCommand(c, {"--help"});
    }
    if (!help_topic.empty()) {
      std::fprintf(stderr, "%s: no command '%s'\nRun '%s --help' for the commands.\n",
                   program.c_str(), help_topic.c_str(), program.c_str());
      return kExitUsage;
    }
    // app->help() would be help's own now that it is the parsed command.
    std::fputs(
        app->get_formatter()->make_help(app.get(), program, CLI::AppFormatMode::Normal).c_str(),
        stdout);
    return kExitOk;
  }
  for (const Command& c : commands) {
    const CLI::App* sub = app->get_subcommand(c.name);
    if (sub->parsed()) return RunCommand(c, sub->remaining());
  }
  std::fprintf(stderr, "%s: a command is required\n\n%s", program.c_str(), app->help().c_str());
  return kExitUsage;
}

}  // namespace ctab::cli
