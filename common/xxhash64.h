// XXH64 (Yann Collet's xxHash, 64-bit variant), implemented from the public
// algorithm description; standard library only so the runtime can verify
// section checksums without an extra dependency. Tests compare it with
// Debian's libxxhash on random inputs.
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
  uint64_t v_[4];
  uint64_t seed_;
  uint64_t total_ = 0;
  unsigned char buf_[32];
  size_t buf_size_ = 0;
};

}  // namespace ctab

#endif  // CTAB_COMMON_XXHASH64_H_
