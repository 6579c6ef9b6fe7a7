#include "builder/report/gray_png.h"

#include <png.h>

namespace ctab {
namespace {

void AppendToString(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data),
                                                          length);
}

void NoFlush(png_structp) {}

}  // namespace

Result<std::string> EncodeGrayPng(uint32_t width, uint32_t height,
                                  const std::vector<uint8_t>& pixels) {
  if (width == 0 || height == 0 || pixels.size() != size_t{width} * height) {
    return Status::InvalidArgument("png: the image is empty or its pixels do not match its size");
  }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) return Status::Internal("png: cannot create the writer");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return Status::Internal("png: cannot create the header");
  }
  std::string out;
  // libpng reports errors by longjmp: nothing with a destructor may be
  // created between here and the end of the encoding.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return Status::Internal("png: libpng failed to encode the image");
  }
  png_set_write_fn(png, &out, AppendToString, NoFlush);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (uint32_t y = 0; y < height; ++y) {
    png_write_row(png, const_cast<png_bytep>(&pixels[size_t{y} * width]));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace ctab
