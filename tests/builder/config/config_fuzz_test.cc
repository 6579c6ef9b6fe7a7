// Robustness: randomly broken versions of the shipped configs (characters
// deleted, duplicated or replaced) must never crash or throw, and every
// rejection must still be a well-formed "<file>:<line>: <path>: <message>".
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "builder/config/cell_config.h"

namespace ctab {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Characters that matter to YAML or to our parsers, for replacements.
constexpr char kAlphabet[] = "-:[]{},&*!|>'\"#%@ \n\t0123456789.eE+xyz_";

std::string Mutate(std::string text, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> edits(1, 4);
  const int n = edits(rng);
  for (int k = 0; k < n && !text.empty(); ++k) {
    std::uniform_int_distribution<size_t> at(0, text.size() - 1);
    const size_t i = at(rng);
    switch (rng() % 3) {
      case 0:
        text.erase(i, 1 + rng() % 3);
        break;
      case 1:
        text.insert(i, text.substr(i, 1 + rng() % 8));
        break;
      default:
        text[i] = kAlphabet[rng() % (sizeof(kAlphabet) - 1)];
        break;
    }
  }
  return text;
}

int CountLines(const std::string& s) {
  int n = 1;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(ConfigFuzzTest, MutatedShippedConfigsNeverCrash) {
  const char* files[] = {"two_delta.yaml", "two_delta_fine.yaml", "three_delta_line.yaml",
                         "four_delta_conveyor.yaml"};
  constexpr int kFiles = sizeof files / sizeof files[0];
  constexpr int kVariants = 2000;  // the brief's count, spread over the shipped files
  std::mt19937_64 rng(20261214);   // fixed seed: a failure reproduces
  int accepted = 0, rejected = 0;
  for (int v = 0; v < kVariants; ++v) {
    const char* file = files[v % kFiles];
    const std::string original = ReadFile(std::string(CTAB_SOURCE_DIR) + "/configs/" + file);
    ASSERT_FALSE(original.empty()) << file;
    const std::string text = Mutate(original, rng);
    bool threw = false;
    Result<CellConfig> r = Status::Internal("not run");
    try {
      r = ParseCellConfig(text, file);
    } catch (...) {
      threw = true;
    }
    ASSERT_FALSE(threw) << "variant " << v << " threw:\n" << text;
    if (r.ok()) {
      ++accepted;
      EXPECT_GE(r->robots.size(), 2u);
      continue;
    }
    ++rejected;
    // "<file>:<line>: " with 1 <= line <= lines in the text, then a path and message.
    const std::string& m = r.status().message();
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << m;
    const std::string prefix = std::string(file) + ":";
    ASSERT_EQ(m.rfind(prefix, 0), 0u) << m;
    size_t end = m.find(": ", prefix.size());
    ASSERT_NE(end, std::string::npos) << m;
    const std::string line = m.substr(prefix.size(), end - prefix.size());
    ASSERT_FALSE(line.empty()) << m;
    ASSERT_EQ(line.find_first_not_of("0123456789"), std::string::npos) << m;
    const int n = std::stoi(line);
    EXPECT_GE(n, 1) << m;
    EXPECT_LE(n, CountLines(text) + 1) << m;
    EXPECT_NE(m.find(": ", end + 2), std::string::npos) << "no key path: " << m;
  }
  // Both outcomes must occur, or the mutations test nothing.
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, kVariants / 4);
  std::printf("fuzz: %d accepted, %d rejected\n", accepted, rejected);
}

}  // namespace
}  // namespace ctab
