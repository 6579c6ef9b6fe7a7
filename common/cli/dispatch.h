// main() of a binary made of subcommands (ctab, ctab-build).
//
// The top level knows the commands' names for --help, --version and its
// errors; each command parses its own arguments (and its --help) with
// MakeApp/Parse, so `PROGRAM COMMAND ARGS...` hands ARGS to the command
// exactly as given (mpirun's argv included, and ctab-serve is `ctab serve`).
#ifndef CTAB_COMMON_CLI_DISPATCH_H_
#define CTAB_COMMON_CLI_DISPATCH_H_

#include <span>
#include <string>

namespace ctab::cli {

struct Command {
  const char* name;
  const char* summary;                // one line for `PROGRAM --help`
  int (*run)(int argc, char** argv);  // argv[0] is the command name, then its arguments
};

// `PROGRAM --help | help [COMMAND] | --version | COMMAND ARGS...`: runs the
// named command and returns its exit code; a missing or unknown command is
// a usage error (kExitUsage), named on stderr. `version` is the whole
// --version line.
int RunCommands(const std::string& program, const std::string& description,
                const std::string& version, std::span<const Command> commands, int argc,
                char** argv);

}  // namespace ctab::cli

#endif  // CTAB_COMMON_CLI_DISPATCH_H_
