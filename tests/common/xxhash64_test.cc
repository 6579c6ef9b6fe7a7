// Xxh64 (xxHash's header compiled inline) against published XXH64 values
// and against Debian's shared libxxhash on random inputs of every length
// that exercises the stripe and tail paths, one-shot and streaming.
#include "common/xxhash64.h"

#include <gtest/gtest.h>
#include <xxhash.h>

#include <random>
#include <string>

namespace ctab {
namespace {

TEST(Xxh64Test, KnownEmptyValue) {
  // XXH64 of the empty input with seed 0, as published with the algorithm.
  EXPECT_EQ(Xxh64("", 0, 0), 0xEF46DB3751D8E999ULL);
}

TEST(Xxh64Test, KnownVectors) {
  EXPECT_EQ(Xxh64(nullptr, 0), 0xEF46DB3751D8E999ULL);
  EXPECT_EQ(Xxh64("", 0, 1), 0xD5AFBA1336A3BE4BULL);
  EXPECT_EQ(Xxh64("a", 1), 0xD24EC4F1A98C6E5BULL);
  EXPECT_EQ(Xxh64("abc", 3), 0x44BC2CF5AD770999ULL);
  const std::string fox = "The quick brown fox jumps over the lazy dog";  // > one 32-byte stripe
  EXPECT_EQ(Xxh64(fox.data(), fox.size()), 0x0B242D361FDA71BCULL);
  Xxh64Stream s;
  s.Update(fox.data(), 10);
  s.Update(nullptr, 0);
  s.Update(fox.data() + 10, fox.size() - 10);
  EXPECT_EQ(s.Digest(), 0x0B242D361FDA71BCULL);
}

TEST(Xxh64Test, MatchesLibxxhashOnRandomInputs) {
  std::mt19937_64 rng(1234);
  for (size_t len = 0; len < 300; ++len) {
    for (int rep = 0; rep < 5; ++rep) {
      std::string data(len, '\0');
      for (auto& ch : data) ch = static_cast<char>(rng());
      uint64_t seed = rep == 0 ? 0 : rng();
      ASSERT_EQ(Xxh64(data.data(), data.size(), seed), XXH64(data.data(), data.size(), seed))
          << "len " << len;
    }
  }
}

TEST(Xxh64Test, StreamingEqualsOneShot) {
  std::mt19937_64 rng(99);
  std::string data(5000, '\0');
  for (auto& ch : data) ch = static_cast<char>(rng());
  for (int trial = 0; trial < 200; ++trial) {
    Xxh64Stream s(17);
    size_t pos = 0;
    while (pos < data.size()) {
      size_t n = std::min<size_t>(data.size() - pos, rng() % 70);
      s.Update(data.data() + pos, n);
      pos += n;
    }
    ASSERT_EQ(s.Digest(), Xxh64(data.data(), data.size(), 17));
  }
}

}  // namespace
}  // namespace ctab
