// EncodeGrayPng: the bytes decode, through libpng's reader, to exactly the
// pixels given; bad sizes are refused.
#include "builder/report/gray_png.h"

#include <gtest/gtest.h>
#include <png.h>

#include <random>
#include <vector>

namespace ctab {
namespace {

std::vector<uint8_t> Decode(const std::string& bytes, uint32_t* width, uint32_t* height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) return {};
  image.format = PNG_FORMAT_GRAY;
  std::vector<uint8_t> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) return {};
  *width = image.width;
  *height = image.height;
  return pixels;
}

TEST(GrayPng, DecodesToThePixelsGiven) {
  std::mt19937 rng(7);
  for (const auto& [w, h] : {std::pair{1u, 1u}, {3u, 5u}, {257u, 2u}, {64u, 300u}}) {
    std::vector<uint8_t> px(size_t{w} * h);
    for (uint8_t& p : px) p = static_cast<uint8_t>(rng());
    Result<std::string> png = EncodeGrayPng(w, h, px);
    ASSERT_TRUE(png.ok()) << png.status().ToString();
    uint32_t dw = 0, dh = 0;
    EXPECT_EQ(Decode(png.value(), &dw, &dh), px) << w << "x" << h;
    EXPECT_EQ(dw, w);
    EXPECT_EQ(dh, h);
  }
}

TEST(GrayPng, RefusesEmptyAndMisSizedImages) {
  EXPECT_FALSE(EncodeGrayPng(0, 4, {}).ok());
  EXPECT_FALSE(EncodeGrayPng(2, 2, std::vector<uint8_t>(3)).ok());
}

}  // namespace
}  // namespace ctab
