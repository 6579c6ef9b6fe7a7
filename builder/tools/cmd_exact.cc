// ctab-build exact CONFIG [--input FILE]
//
// The exact collision check (docs/cell-model.md Section 4) on queries in the text form of
// docs/cell-model.md Section 5: one answer line per query line, read from FILE or stdin.
// Comment and blank lines get no answer; a bad line gets "invalid <reason>"
// and the stream goes on. A config that does not load exits 1 with the
// loader's message; usage errors exit 2.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include "builder/config/cell_config.h"
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "builder/tools/commands.h"
#include "common/cli/cli.h"
#include "common/query_text.h"

namespace ctab {
namespace {

int Serve(const ExactChecker& checker, std::istream& in, bool flush_each) {
  std::string line;
  while (std::getline(in, line)) {
    const ParsedLine parsed = ParseQueryLine(line, checker.robot_count());
    std::string answer;
    if (parsed.kind == LineKind::kSkip) continue;
    if (parsed.kind == LineKind::kInvalid) {
      answer = FormatAnswer(AnswerKind::kInvalid, {}, parsed.reason);
    } else {
      answer = checker.Format(checker.Check(parsed.values.data()));
    }
    answer += '\n';
    std::fwrite(answer.data(), 1, answer.size(), stdout);
    // On stdin, interactive use (a controller piping queries one at a time)
    // needs each answer as soon as it is known.
    if (flush_each) std::fflush(stdout);
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace

int RunExact(int argc, char** argv) {
  std::string config_path, input_path;
  auto app = cli::MakeApp(
      "ctab-build exact",
      "Reads queries (3 numbers per robot: TCP x y z in that robot's base frame, in\n"
      "config order, separated by spaces or commas; '#' starts a comment line) from\n"
      "FILE or stdin and prints one answer per query:\n"
      "  free | collision a-b [c-d ...] | outside name [...] | invalid reason\n"
      "A bad line is answered 'invalid ...' and the stream goes on. Exit status 1\n"
      "if CONFIG does not load, 2 on usage errors.");
  app->add_option("CONFIG", config_path, "the cell config (YAML)")->required();
  app->add_option("--input", input_path, "read the queries from FILE (default, or -: stdin)")
      ->type_name("FILE");
  if (const std::optional<int> code = cli::Parse(*app, argc, argv)) return *code;
  Result<CellConfig> config = LoadCellConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "ctab-build exact: %s\n", config.status().ToString().c_str());
    return 1;
  }
  const ExactChecker checker = MakeExactChecker(*config);
  if (input_path.empty() || input_path == "-") {
    std::ios::sync_with_stdio(false);
    return Serve(checker, std::cin, /*flush_each=*/true);
  }
  std::ifstream in(input_path);
  if (!in) {
    std::fprintf(stderr, "ctab-build exact: cannot read '%s': %s\n", input_path.c_str(),
                 std::strerror(errno));
    return 1;
  }
  return Serve(checker, in, false);
}

}  // namespace ctab
