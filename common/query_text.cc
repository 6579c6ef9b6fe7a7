#include "common/query_text.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace ctab {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

}  // namespace

ParsedLine ParseQueryLine(std::string_view line, int robots) {
  ParsedLine out;
  size_t i = 0;
  while (i < line.size() && IsBlank(line[i])) ++i;
  if (i == line.size() || line[i] == '#') return out;  // kSkip

  const size_t expected = static_cast<size_t>(3 * robots);
  out.kind = LineKind::kQuery;
  bool need_value = true;  // a comma was seen (or start): a number must follow
  while (true) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    if (i == line.size()) {
      if (need_value && !out.values.empty()) {
        out.kind = LineKind::kInvalid;
        out.reason = "trailing comma";
      }
      break;
    }
    if (line[i] == ',') {
      if (need_value) {
        out.kind = LineKind::kInvalid;
        out.reason = "empty field";
        break;
      }
      need_value = true;
      ++i;
      continue;
    }
    size_t end = i;
    while (end < line.size() && !IsBlank(line[end]) && line[end] != ',') ++end;
    std::string token(line.substr(i, end - i));
    errno = 0;
    char* stop = nullptr;
    double v = std::strtod(token.c_str(), &stop);
    if (stop != token.c_str() + token.size() || token.empty()) {
      out.kind = LineKind::kInvalid;
      out.reason = "not a number: '" + token + "'";
      break;
    }
    if (!std::isfinite(v)) {
      out.kind = LineKind::kInvalid;
      out.reason = "not finite: '" + token + "'";
      break;
    }
    if (out.values.size() == expected) {
      out.kind = LineKind::kInvalid;
      out.reason = "expected " + std::to_string(expected) + " numbers, got more";
      break;
    }
    out.values.push_back(v);
    need_value = false;
    i = end;
  }
  if (out.kind == LineKind::kQuery && out.values.size() != expected) {
    out.kind = LineKind::kInvalid;
    out.reason = "expected " + std::to_string(expected) + " numbers, got " +
                 std::to_string(out.values.size());
  }
  if (out.kind == LineKind::kInvalid) out.values.clear();
  return out;
}

std::string FormatAnswer(AnswerKind kind, const std::vector<std::string>& names,
                         std::string_view reason) {
  std::string s;
  switch (kind) {
    case AnswerKind::kFree: return "free";
    case AnswerKind::kCollision: s = "collision"; break;
    case AnswerKind::kOutside: s = "outside"; break;
    case AnswerKind::kInvalid:
      s = "invalid";
      if (!reason.empty()) {
        s += ' ';
        s += reason;
      }
      return s;
  }
  for (const auto& n : names) {
    s += ' ';
    s += n;
  }
  return s;
}

}  // namespace ctab
