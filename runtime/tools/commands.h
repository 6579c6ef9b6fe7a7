// The subcommands of `ctab`, the runtime's command-line tool. Each lives in
// its own cmd_<name>.cc, parses its arguments with common/cli (MakeApp
// "ctab <name>", Parse) and returns the exit code (common/cli/cli.h: 0 ok,
// 1 failure, 2 usage). To add one: declare it here, add it to kCommands in
// ctab_main.cc and its file to runtime/tools/CMakeLists.txt.
#ifndef CTAB_RUNTIME_TOOLS_COMMANDS_H_
#define CTAB_RUNTIME_TOOLS_COMMANDS_H_

namespace ctab::cli {

int RunQuery(int argc, char** argv);
int RunInfo(int argc, char** argv);
int RunServe(int argc, char** argv);  // runtime/dds/serve_cli.cc (only with DDS)
int RunAsk(int argc, char** argv);    // runtime/dds/ask_command.cc (only with DDS)

}  // namespace ctab::cli

#endif  // CTAB_RUNTIME_TOOLS_COMMANDS_H_
