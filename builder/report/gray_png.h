// 8-bit grayscale images as PNG bytes, through libpng, for the report's
// figures (the slice mosaics).
//
// Thread safety: reentrant (each call has its own libpng state).
#ifndef CTAB_BUILDER_REPORT_GRAY_PNG_H_
#define CTAB_BUILDER_REPORT_GRAY_PNG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace ctab {

// `pixels`: width * height gray levels, row-major, row 0 at the top.
// REQUIRES: pixels.size() == width * height. kInvalidArgument for an empty
// or mis-sized image, kInternal if libpng fails.
Result<std::string> EncodeGrayPng(uint32_t width, uint32_t height,
                                  const std::vector<uint8_t>& pixels);

}  // namespace ctab

#endif  // CTAB_BUILDER_REPORT_GRAY_PNG_H_
