// Xxh64 over xxHash's reference implementation. XXH_INLINE_ALL makes every
// xxHash function static inline here (and renames them), so neither
// libctab.a nor libctab.so has an xxHash symbol to resolve or to export.
#include "common/xxhash64.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

#include <new>

namespace ctab {
namespace {

static_assert(sizeof(XXH64_state_t) <= 96, "Xxh64Stream::state_ too small for XXH64_state_t");
static_assert(alignof(XXH64_state_t) <= 8, "Xxh64Stream::state_ under-aligned for XXH64_state_t");

}  // namespace

uint64_t Xxh64(const void* data, size_t size, uint64_t seed) {
  return XXH64(data, size, seed);
}

Xxh64Stream::Xxh64Stream(uint64_t seed) {
  XXH64_reset(new (state_) XXH64_state_t, seed);
}

void Xxh64Stream::Update(const void* data, size_t size) {
  // XXH64_update only fails on a null input with a non-zero size.
  XXH64_update(reinterpret_cast<XXH64_state_t*>(state_), data, size);
}

uint64_t Xxh64Stream::Digest() const {
  return XXH64_digest(reinterpret_cast<const XXH64_state_t*>(state_));
}

}  // namespace ctab
