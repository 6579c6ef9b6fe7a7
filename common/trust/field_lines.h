// The strict line format of the trust files (keys, signatures): a first
// line naming the format, then one "name value" line per field, in a fixed
// order, each ending in '\n', nothing after the last. Anything else (a
// missing or extra line, another order, a CR, a byte outside printable
// ASCII, a file over its size bound) is refused with the line it failed on.
#ifndef CTAB_COMMON_TRUST_FIELD_LINES_H_
#define CTAB_COMMON_TRUST_FIELD_LINES_H_

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace ctab::trust {

// Reads a whole file of at most max_bytes (more: refused, not truncated).
Result<std::string> ReadBoundedFile(const std::string& path, size_t max_bytes);

// Splits text into the values of names (in that order) after the header
// line. what names the file in errors.
Result<std::vector<std::string>> ParseFieldLines(std::string_view text, std::string_view header,
                                                 const std::vector<std::string_view>& names,
                                                 size_t max_bytes, const std::string& what);

// Printable ASCII (0x20..0x7e), at most max_size characters.
bool IsPrintableText(std::string_view s, size_t max_size);

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_FIELD_LINES_H_
