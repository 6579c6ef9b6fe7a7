// ctab query TABLE [--input FILE]: reads queries (docs/cell-model.md Section 5, one per
// line) from FILE or standard input and prints one answer line per query,
// with the tokens and formatting `ctab-build exact` uses (common/query_text.h).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "common/cli/cli.h"
#include "common/query_text.h"
#include "ctab/ctab.h"
#include "runtime/tools/commands.h"

namespace ctab::cli {

int RunQuery(int argc, char** argv) {
  std::string table_path, input_path;
  auto app = MakeApp("ctab query",
                     "Answers collision queries from TABLE. Each input line holds 3 numbers per\n"
                     "robot (TCP x y z in that robot's base frame, config order), separated by\n"
                     "spaces or commas; '#' starts a comment line. Each query gets one line:\n"
                     "  free | collision a-b [c-d ...] | outside name [...] | invalid reason\n"
                     "Reads standard input unless --input FILE is given.");
  app->add_option("TABLE", table_path, "the table (.ctab)")->required();
  app->add_option("--input", input_path, "read the queries from FILE (default: standard input)")
      ->type_name("FILE");
  if (auto rc = Parse(*app, argc, argv)) return *rc;
  ctab_table* t = nullptr;
  int rc = ctab_open(table_path.c_str(), &t);
  if (rc != 0) {
    std::fprintf(stderr, "ctab query: %s: %s\n", ctab_strerror(rc), ctab_last_error_detail());
    return kExitFailure;
  }
  std::ifstream file;
  std::istream* in = &std::cin;
  if (!input_path.empty()) {
    file.open(input_path);
    if (!file) {
      std::fprintf(stderr, "ctab query: cannot read %s: %s\n", input_path.c_str(),
                   std::strerror(errno));
      ctab_close(t);
      return kExitFailure;
    }
    in = &file;
  }
  const int robots = ctab_robot_count(t);
  const int pairs = ctab_pair_count(t);
  std::vector<std::string> pair_names;
  for (int k = 0; k < pairs; ++k) {
    int a = 0, b = 0;
    ctab_pair_robots(t, k, &a, &b);
    pair_names.push_back(std::string(ctab_robot_name(t, a)) + "-" + ctab_robot_name(t, b));
  }
  std::vector<double> lo(3 * robots), hi(3 * robots);
  for (int r = 0; r < robots; ++r) ctab_robot_workspace(t, r, &lo[3 * r], &hi[3 * r]);

  std::string line, out;
  std::vector<std::string> names;
  while (std::getline(*in, line)) {
    ParsedLine p = ParseQueryLine(line, robots);
    if (p.kind == LineKind::kSkip) continue;
    names.clear();
    if (p.kind == LineKind::kInvalid) {
      out = FormatAnswer(AnswerKind::kInvalid, names, p.reason);
    } else {
      uint64_t mask = 0;
      const int q = ctab_query(t, p.values.data(), &mask);
      if (q == CTAB_COLLISION) {
        for (int k = 0; k < pairs; ++k) {
          if ((mask >> k) & 1) names.push_back(pair_names[k]);
        }
        out = FormatAnswer(AnswerKind::kCollision, names);
      } else if (q == CTAB_E_OUTSIDE) {
        for (int r = 0; r < robots; ++r) {
          for (int a = 0; a < 3; ++a) {
            const double v = p.values[3 * r + a];
            if (!(v >= lo[3 * r + a] && v <= hi[3 * r + a])) {
              names.push_back(ctab_robot_name(t, r));
              break;
            }
          }
        }
        out = FormatAnswer(AnswerKind::kOutside, names);
      } else if (q == CTAB_FREE) {
        out = FormatAnswer(AnswerKind::kFree, names);
      } else {
        out = FormatAnswer(AnswerKind::kInvalid, names, ctab_strerror(q));
      }
    }
    out += '\n';
    std::fwrite(out.data(), 1, out.size(), stdout);
  }
  ctab_close(t);
  if (std::fflush(stdout) != 0) return kExitFailure;
  return kExitOk;
}

}  // namespace ctab::cli
