#include "common/query_text.h"

#include <gtest/gtest.h>

namespace ctab {
namespace {

struct LineCase {
  const char* name;
  const char* line;
  int robots;
  LineKind kind;
  std::vector<double> values;
  const char* reason_contains;
};

const LineCase kLines[] = {
    {"spaces", "0.1 0.2 -0.7 0 0 -0.6", 2, LineKind::kQuery, {0.1, 0.2, -0.7, 0, 0, -0.6}, ""},
    {"commas", "0.1,0.2,-0.7,0,0,-0.6", 2, LineKind::kQuery, {0.1, 0.2, -0.7, 0, 0, -0.6}, ""},
    {"comma_space", " 1, 2 ,3\t4 5, 6 ", 2, LineKind::kQuery, {1, 2, 3, 4, 5, 6}, ""},
    {"exponent", "1e-1 2E0 -3 0 0 0", 2, LineKind::kQuery, {0.1, 2, -3, 0, 0, 0}, ""},
    {"three_robots", "1 2 3 4 5 6 7 8 9", 3, LineKind::kQuery, {1, 2, 3, 4, 5, 6, 7, 8, 9}, ""},
    {"comment", "# a comment", 2, LineKind::kSkip, {}, ""},
    {"indented_comment", "   # x", 2, LineKind::kSkip, {}, ""},
    {"blank", "  \t ", 2, LineKind::kSkip, {}, ""},
    {"empty", "", 2, LineKind::kSkip, {}, ""},
    {"crlf", "1 2 3 4 5 6\r", 2, LineKind::kQuery, {1, 2, 3, 4, 5, 6}, ""},
    {"too_few", "1 2 3 4 5", 2, LineKind::kInvalid, {}, "expected 6 numbers, got 5"},
    {"too_many", "1 2 3 4 5 6 7", 2, LineKind::kInvalid, {}, "got more"},
    {"word", "1 2 x 4 5 6", 2, LineKind::kInvalid, {}, "not a number: 'x'"},
    {"nan", "1 2 nan 4 5 6", 2, LineKind::kInvalid, {}, "not finite"},
    {"inf", "1 2 3 -inf 5 6", 2, LineKind::kInvalid, {}, "not finite"},
    {"overflow", "1 2 3 1e999 5 6", 2, LineKind::kInvalid, {}, "not finite"},
    {"trailing_junk", "1 2 3 4 5 6x", 2, LineKind::kInvalid, {}, "not a number"},
    {"double_comma", "1,,2 3 4 5 6", 2, LineKind::kInvalid, {}, "empty field"},
    {"leading_comma", ",1 2 3 4 5 6", 2, LineKind::kInvalid, {}, "empty field"},
    {"trailing_comma", "1 2 3 4 5 6,", 2, LineKind::kInvalid, {}, "trailing comma"},
    {"hex_is_a_number_for_strtod_but_ok", "0x1 2 3 4 5 6", 2, LineKind::kQuery, {1, 2, 3, 4, 5, 6}, ""},
};

class ParseQueryLineTest : public ::testing::TestWithParam<LineCase> {};

TEST_P(ParseQueryLineTest, Parses) {
  const LineCase& c = GetParam();
  ParsedLine p = ParseQueryLine(c.line, c.robots);
  EXPECT_EQ(p.kind, c.kind);
  EXPECT_EQ(p.values, c.values);
  EXPECT_NE(p.reason.find(c.reason_contains), std::string::npos) << p.reason;
  if (c.kind != LineKind::kInvalid) {
    EXPECT_TRUE(p.reason.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Lines, ParseQueryLineTest, ::testing::ValuesIn(kLines),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(FormatAnswerTest, Tokens) {
  EXPECT_EQ(FormatAnswer(AnswerKind::kFree, {}), "free");
  EXPECT_EQ(FormatAnswer(AnswerKind::kCollision, {"left-right"}), "collision left-right");
  EXPECT_EQ(FormatAnswer(AnswerKind::kCollision, {"a-b", "b-c"}), "collision a-b b-c");
  EXPECT_EQ(FormatAnswer(AnswerKind::kOutside, {"left"}), "outside left");
  EXPECT_EQ(FormatAnswer(AnswerKind::kInvalid, {}, "not a number: 'x'"),
            "invalid not a number: 'x'");
}

TEST(ParseQueryLineTest, NeverCrashesOnGarbage) {
  std::string alphabet = "0123456789.,-+eE \t#xnaif";
  uint64_t s = 1;
  for (int i = 0; i < 20000; ++i) {
    std::string line;
    int len = static_cast<int>(s % 40);
    for (int k = 0; k < len; ++k) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      line += alphabet[(s >> 33) % alphabet.size()];
    }
    ParsedLine p = ParseQueryLine(line, 2);
    if (p.kind == LineKind::kQuery) {
      ASSERT_EQ(p.values.size(), 6u) << line;
    }
    if (p.kind == LineKind::kInvalid) {
      ASSERT_FALSE(p.reason.empty()) << line;
    }
  }
}

}  // namespace
}  // namespace ctab
