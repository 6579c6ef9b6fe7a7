// Lower-case hexadecimal for the trust files (keys, signatures): written
// lower case, read strictly (lower case only, exact length), so one value
// has one spelling.
#ifndef CTAB_COMMON_TRUST_HEX_H_
#define CTAB_COMMON_TRUST_HEX_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace ctab::trust {

std::string ToHex(const uint8_t* data, size_t size);
// Decodes exactly size bytes from 2 * size lower-case hex digits; false on
// any other length or character.
bool FromHex(std::string_view hex, uint8_t* out, size_t size);

}  // namespace ctab::trust

#endif  // CTAB_COMMON_TRUST_HEX_H_
