// Finding and counting one byte in deck text, the two scans every card reader makes per line.
// A deck's lines are short (56-80 bytes for node and shell cards), so a library memchr per
// line spends much of its time in the call and its alignment prologue: inline 16-byte SSE2
// steps do the same in a few instructions. Counting uses byte-wide counters summed every 255
// steps, several times faster than std::count, which GCC widens to 64-bit lanes.
// Both read only inside [p, end): safe at the end of a file mapping.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>

#if defined(__SSE2__) && defined(__x86_64__)
#define MW_BYTE_SCAN_SSE2 1
#include <emmintrin.h>
#endif

namespace mw {

// The first c in [p, end), or end.
inline const char* find_byte(const char* p, const char* end, char c) {
#if defined(MW_BYTE_SCAN_SSE2)
  const __m128i needle = _mm_set1_epi8(c);
  for (; end - p >= 16; p += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    if (const int mask = _mm_movemask_epi8(_mm_cmpeq_epi8(v, needle)); mask != 0) return p + __builtin_ctz(mask);
  }
  for (; p < end; ++p)
    if (*p == c) return p;
  return end;
#else
  if (p == end) return end;  // memchr wants a valid pointer even for no bytes
  const void* hit = std::memchr(p, c, static_cast<std::size_t>(end - p));
  return hit ? static_cast<const char*>(hit) : end;
#endif
}

// How many bytes of [p, end) are c.
inline std::size_t count_byte(const char* p, const char* end, char c) {
  std::size_t n = 0;
#if defined(MW_BYTE_SCAN_SSE2)
  const __m128i needle = _mm_set1_epi8(c);
  const __m128i zero = _mm_setzero_si128();
  // Four byte counters per step of 64 bytes; each counter takes at most 255 hits.
  while (end - p >= 64) {
    const std::size_t steps = std::min<std::size_t>(255, static_cast<std::size_t>(end - p) / 64);
    __m128i a0 = zero, a1 = zero, a2 = zero, a3 = zero;
    for (std::size_t s = 0; s < steps; ++s, p += 64) {
      const auto* q = reinterpret_cast<const __m128i*>(p);
      a0 = _mm_sub_epi8(a0, _mm_cmpeq_epi8(_mm_loadu_si128(q), needle));
      a1 = _mm_sub_epi8(a1, _mm_cmpeq_epi8(_mm_loadu_si128(q + 1), needle));
      a2 = _mm_sub_epi8(a2, _mm_cmpeq_epi8(_mm_loadu_si128(q + 2), needle));
      a3 = _mm_sub_epi8(a3, _mm_cmpeq_epi8(_mm_loadu_si128(q + 3), needle));
    }
    // Sum of absolute differences against zero: the byte counters added into two 64-bit lanes.
    const __m128i sum = _mm_add_epi64(_mm_add_epi64(_mm_sad_epu8(a0, zero), _mm_sad_epu8(a1, zero)),
                                      _mm_add_epi64(_mm_sad_epu8(a2, zero), _mm_sad_epu8(a3, zero)));
    n += static_cast<std::size_t>(_mm_cvtsi128_si64(sum)) +
         static_cast<std::size_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(sum, sum)));
  }
#endif
  return n + static_cast<std::size_t>(std::count(p, end, c));
}

}  // namespace mw
