// The compressed size of a packed collision bitmap: the yardstick the report
// sets beside each stored layout (a lower bound that a general-purpose
// compressor reaches without knowing the structure). In process, through
// liblzma (xz preset 9, one block, CRC64: the bytes `xz -9 -T1` writes) and
// libzstd (level 19, one frame: the bytes `zstd -19` writes).
//
// Thread safety: reentrant; each call allocates its own output buffer.
#ifndef CTAB_BUILDER_REPORT_COMPRESSED_SIZE_H_
#define CTAB_BUILDER_REPORT_COMPRESSED_SIZE_H_

#include <cstdint>
#include <string>

#include "common/status.h"

namespace ctab {

// Size of `bytes` compressed with `tool` ("xz" or "zstd").
// kInvalidArgument for another tool; kInternal if the library fails (out of
// memory).
Result<uint64_t> CompressedSize(const std::string& bytes, const std::string& tool);

}  // namespace ctab

#endif  // CTAB_BUILDER_REPORT_COMPRESSED_SIZE_H_
