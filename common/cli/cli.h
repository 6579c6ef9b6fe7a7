// Command lines of every ctab binary: CLI11 with the project's conventions.
//
// Every command builds a CLI::App with MakeApp, adds its options (shared
// ones through the Add* helpers below, so one option has one range and one
// help text in every command), and calls Parse. Parse handles --help and
// errors the same way everywhere: help goes to stdout with exit code 0; an
// error names the option, goes to stderr with a pointer to --help, exit 2.
// `--flag value` and `--flag=value` both work for every option (CLI11).
#ifndef CTAB_COMMON_CLI_CLI_H_
#define CTAB_COMMON_CLI_CLI_H_

#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace ctab::cli {

// Exit codes of every binary (README "Exit codes").
inline constexpr int kExitOk = 0;       // done; for checks (verify, info --trust): passed
inline constexpr int kExitFailure = 1;  // ran and failed: unreadable or refused input, failed check
inline constexpr int kExitUsage = 2;    // wrong command line: unknown option, bad value, missing argument

// Ranges of options shared across commands.
inline constexpr int64_t kMaxDomain = 232;  // DDS domain ids (RTPS port mapping: 0..232)

// A command's App: `program` is what usage lines show ("ctab-build build").
std::unique_ptr<CLI::App> MakeApp(const std::string& program, const std::string& description);

// Parses argv (argv[0] is the command's own name and is skipped). Returns
// nullopt when the command should run, else the exit code to return: 0
// after --help (or --version, if the app has one), kExitUsage after a
// printed error.
std::optional<int> Parse(CLI::App& app, int argc, char** argv);

// Shared options. Each returns the option so a command can mark it
// required or add to its help.
CLI::Option* AddDomain(CLI::App& app, int* domain);           // --domain N (0..232)
CLI::Option* AddDdsConfig(CLI::App& app, std::string* file);  // --config FILE (Cyclone DDS XML)
CLI::Option* AddQuiet(CLI::App& app, bool* quiet);            // -q, --quiet

}  // namespace ctab::cli

#endif  // CTAB_COMMON_CLI_CLI_H_
