// XXH64 (Yann Collet's xxHash, 64-bit variant). The implementation is
// xxHash's own header (Debian libxxhash-dev) compiled inline into
// xxhash64.cc, so libctab verifies section checksums without linking
// libxxhash: no xxHash symbol is defined or needed outside that file.
#ifndef CTAB_COMMON_XXHASH64_H_
#define CTAB_COMMON_XXHASH64_H_

#include <cstddef>
#include <cstdint>

namespace ctab {

uint64_t Xxh64(const void* data, size_t size, uint64_t seed = 0);

// Streaming form for data that arrives in pieces; same result as one call.
class Xxh64Stream {
 public:
  explicit Xxh64Stream(uint64_t seed = 0);
  void Update(const void* data, size_t size);
  uint64_t Digest() const;

 private:
  // xxHash's XXH64_state_t, kept opaque so this header does not need
  // xxhash.h; xxhash64.cc checks that it fits.
  alignas(8) unsigned char state_[96];
};

}  // namespace ctab

#endif  // CTAB_COMMON_XXHASH64_H_
