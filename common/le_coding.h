// Little-endian fixed-width coding of the table file (schemas/table_format.md).
// Standard library only. Put* append to a std::string; Load* read from a
// byte pointer with no alignment requirement (memcpy, which compilers turn
// into a single load on little-endian hosts).
//
// Thread safety: pure functions.
#ifndef CTAB_COMMON_LE_CODING_H_
#define CTAB_COMMON_LE_CODING_H_

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>

namespace ctab {

inline constexpr bool kHostIsLittleEndian = std::endian::native == std::endian::little;

template <typename T>
inline T ByteSwapIfBig(T v) {
  if constexpr (kHostIsLittleEndian || sizeof(T) == 1) {
    return v;
  } else {
    T r = 0;
    for (size_t i = 0; i < sizeof(T); ++i) r = static_cast<T>((r << 8) | ((v >> (8 * i)) & 0xFF));
    return r;
  }
}

template <typename T>
inline T LoadLe(const void* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return ByteSwapIfBig(v);
}
inline uint8_t LoadU8(const void* p) { return *static_cast<const uint8_t*>(p); }
inline uint16_t LoadU16(const void* p) { return LoadLe<uint16_t>(p); }
inline uint32_t LoadU32(const void* p) { return LoadLe<uint32_t>(p); }
inline uint64_t LoadU64(const void* p) { return LoadLe<uint64_t>(p); }
inline int64_t LoadI64(const void* p) { return static_cast<int64_t>(LoadU64(p)); }
inline double LoadF64(const void* p) { return std::bit_cast<double>(LoadU64(p)); }

template <typename T>
inline void PutLe(std::string* out, T v) {
  v = ByteSwapIfBig(v);
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out->append(b, sizeof(T));
}
inline void PutU8(std::string* out, uint8_t v) { out->push_back(static_cast<char>(v)); }
inline void PutU16(std::string* out, uint16_t v) { PutLe(out, v); }
inline void PutU32(std::string* out, uint32_t v) { PutLe(out, v); }
inline void PutU64(std::string* out, uint64_t v) { PutLe(out, v); }
inline void PutI64(std::string* out, int64_t v) { PutLe(out, static_cast<uint64_t>(v)); }
inline void PutF64(std::string* out, double v) { PutLe(out, std::bit_cast<uint64_t>(v)); }

// Overwrites 8 bytes at `pos` (for fields patched after the fact).
inline void StoreU64At(std::string* out, size_t pos, uint64_t v) {
  v = ByteSwapIfBig(v);
  std::memcpy(out->data() + pos, &v, sizeof v);
}
inline void StoreU32At(std::string* out, size_t pos, uint32_t v) {
  v = ByteSwapIfBig(v);
  std::memcpy(out->data() + pos, &v, sizeof v);
}

// Appends zero bytes until out->size() is a multiple of `align`.
inline void PadTo(std::string* out, size_t align) {
  size_t rem = out->size() % align;
  if (rem != 0) out->append(align - rem, '\0');
}

}  // namespace ctab

#endif  // CTAB_COMMON_LE_CODING_H_
