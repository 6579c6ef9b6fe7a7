// The text form of queries and answers (docs/cell-model.md Section 5), shared by
// `ctab-build exact` and `ctab query` so both print the same bytes.
//
// A query line holds 3 numbers per robot (TCP x y z in that robot's base
// frame, config order), separated by spaces, tabs or commas. A line whose
// first non-blank character is '#' is a comment; blank lines are skipped.
// Neither produces an answer.
#ifndef CTAB_COMMON_QUERY_TEXT_H_
#define CTAB_COMMON_QUERY_TEXT_H_

#include <string>
#include <string_view>
#include <vector>

namespace ctab {

enum class LineKind { kSkip, kQuery, kInvalid };

struct ParsedLine {
  LineKind kind = LineKind::kSkip;
  std::vector<double> values;  // 3 * robots numbers when kind == kQuery
  std::string reason;          // why, when kind == kInvalid
};

// Parses one line (without its newline). Never throws; any malformed line
// (wrong count, not a number, NaN, inf, empty field) is kInvalid with a reason.
ParsedLine ParseQueryLine(std::string_view line, int robots);

// The answer tokens of docs/cell-model.md Section 5.
enum class AnswerKind { kFree, kCollision, kOutside, kInvalid };

// "free" | "collision a-b [c-d ...]" | "outside name [name ...]" | "invalid reason".
// `names` are the colliding pairs ("left-right") or the robots outside.
std::string FormatAnswer(AnswerKind kind, const std::vector<std::string>& names,
                         std::string_view reason = {});

}  // namespace ctab

#endif  // CTAB_COMMON_QUERY_TEXT_H_
