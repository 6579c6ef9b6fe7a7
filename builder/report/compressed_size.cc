#include "builder/report/compressed_size.h"

#include <lzma.h>
#include <zstd.h>

#include <vector>

namespace ctab {
namespace {

// xz -9: the highest preset, without the "extreme" flag, as the command does.
constexpr uint32_t kXzPreset = 9;
// zstd -19: the highest level the command offers without --ultra.
constexpr int kZstdLevel = 19;

Result<uint64_t> XzSize(const std::string& bytes) {
  std::vector<uint8_t> out(lzma_stream_buffer_bound(bytes.size()));
  size_t written = 0;
  const lzma_ret rc = lzma_easy_buffer_encode(
      kXzPreset, LZMA_CHECK_CRC64, nullptr, reinterpret_cast<const uint8_t*>(bytes.data()),
      bytes.size(), out.data(), &written, out.size());
  if (rc != LZMA_OK) return Status::Internal("xz: liblzma error " + std::to_string(rc));
  return static_cast<uint64_t>(written);
}

Result<uint64_t> ZstdSize(const std::string& bytes) {
  std::vector<char> out(ZSTD_compressBound(bytes.size()));
  const size_t written =
      ZSTD_compress(out.data(), out.size(), bytes.data(), bytes.size(), kZstdLevel);
  if (ZSTD_isError(written)) {
    return Status::Internal(std::string("zstd: ") + ZSTD_getErrorName(written));
  }
  return static_cast<uint64_t>(written);
}

}  // namespace

Result<uint64_t> CompressedSize(const std::string& bytes, const std::string& tool) {
  if (tool == "xz") return XzSize(bytes);
  if (tool == "zstd") return ZstdSize(bytes);
  return Status::InvalidArgument("unknown compressor " + tool);
}

}  // namespace ctab
