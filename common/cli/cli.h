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

// Number checks for options (->check(...)). CLI11 alone reads integers
// with base prefixes ("010" octal, "0x10" hex), wraps "-1" into an unsigned
// and lets NaN through a range; these read what the commands always read:
// decimal digits (a '-' only where lo < 0), inclusive bounds, no NaN. The
// integer checks hand CLI11 the canonical decimal ("007" -> "7").
CLI::Validator IntRange(int64_t lo, int64_t hi);
CLI::Validator UintRange(uint64_t lo, uint64_t hi);
// A finite number in [lo, hi], or in (lo, hi] with lo_open.
CLI::Validator NumberRange(double lo, double hi, bool lo_open = false);
// The same reading of a number from elsewhere (an environment variable):
// nullopt unless all of `text` is a decimal integer in [lo, hi].
std::optional<int64_t> ParseDecimal(const std::string& text, int64_t lo, int64_t hi);

// Shared options. Each returns the option so a command can mark it
// required or add to its help.
CLI::Option* AddDomain(CLI::App& app, int* domain);           // --domain N (0..232)
CLI::Option* AddDdsConfig(CLI::App& app, std::string* file);  // --config FILE (Cyclone DDS XML)
CLI::Option* AddQuiet(CLI::App& app, bool* quiet);            // -q, --quiet

// Options of the build commands and of every command that names a cell,
// writes a file or draws at random. `default_text` ends the help line
// ("(default: ...)"), the one part that differs between commands.
// Threads: beyond any machine we target. Shards: 2^20 is far beyond any
// useful split (a pair has about 4096 blocks) and keeps K/S within 32 bits.
inline constexpr int64_t kMaxThreads = 4096;
inline constexpr int64_t kMaxShards = int64_t{1} << 20;
inline constexpr int64_t kMaxProcesses = 1024;  // worker processes on one machine
CLI::Option* AddThreads(CLI::App& app, int* threads,
                        const std::string& default_text);  // --threads T (0..4096, 0: all cores)
CLI::Option* AddProcesses(CLI::App& app, int* processes);  // --processes P (1..1024)
CLI::Option* AddShards(CLI::App& app, uint32_t* shards,
                       const std::string& default_text);   // --shards S (1..2^20)
CLI::Option* AddSeed(CLI::App& app, uint64_t* seed,
                     const std::string& default_text);     // --seed S (0..2^64-1)
CLI::Option* AddCell(CLI::App& app, std::string* cell);    // --cell NAME
// -o, --output, --out FILE: `type` names the value in the usage (TABLE,
// DIR, ...), `help` says what is written.
CLI::Option* AddOutput(CLI::App& app, std::string* path, const std::string& type,
                       const std::string& help);
// --version N of a table version (1..2^64-1; commands' own --version, not
// the binary's): sign, publish.
CLI::Option* AddTableVersion(CLI::App& app, uint64_t* version, const std::string& help);

}  // namespace ctab::cli

#endif  // CTAB_COMMON_CLI_CLI_H_
