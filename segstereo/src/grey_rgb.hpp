// Grey of 8-bit RGB rows, the integer weights 1-2-1 ((R + 2G + B + 2) >> 2),
// shared by the census (census.cpp) and the segmenter's line filter
// (line_filter.cpp) so that both make the same grey the same fast way.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__SSSE3__)
#include <tmmintrin.h>
#endif

namespace segstereo {
namespace detail {

// Grey of 8-bit RGB pixels [x, x + 16k), 16 at a time (SSSE3 byte shuffles
// split the interleaved channels); returns where it stopped.
inline int GreyRgb8Fast(const std::uint8_t* row, int w, std::uint16_t* o) {
  int x = 0;
#if defined(__SSSE3__)
  // Source byte of each lane from the three 16-byte loads (-1: none).
  const __m128i r0 = _mm_setr_epi8(0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i r1 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14, -1, -1, -1, -1, -1);
  const __m128i r2 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 4, 7, 10, 13);
  const __m128i g0 = _mm_setr_epi8(1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i g1 = _mm_setr_epi8(-1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1);
  const __m128i g2 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14);
  const __m128i b0 = _mm_setr_epi8(2, 5, 8, 11, 14, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i b1 = _mm_setr_epi8(-1, -1, -1, -1, -1, 1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1);
  const __m128i b2 = _mm_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15);
  const __m128i zero = _mm_setzero_si128(), two = _mm_set1_epi16(2);
  for (; x + 16 <= w; x += 16) {
    const std::uint8_t* p = row + 3 * static_cast<std::ptrdiff_t>(x);
    const __m128i p0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const __m128i p1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16));
    const __m128i p2 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 32));
    const __m128i r = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(p0, r0), _mm_shuffle_epi8(p1, r1)), _mm_shuffle_epi8(p2, r2));
    const __m128i g = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(p0, g0), _mm_shuffle_epi8(p1, g1)), _mm_shuffle_epi8(p2, g2));
    const __m128i b = _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(p0, b0), _mm_shuffle_epi8(p1, b1)), _mm_shuffle_epi8(p2, b2));
    auto half = [&](__m128i rr, __m128i gg, __m128i bb) {
      const __m128i g2x = _mm_slli_epi16(gg, 1);
      return _mm_srli_epi16(_mm_add_epi16(_mm_add_epi16(rr, g2x), _mm_add_epi16(bb, two)), 2);
    };
    _mm_storeu_si128(reinterpret_cast<__m128i*>(o + x),
                     half(_mm_unpacklo_epi8(r, zero), _mm_unpacklo_epi8(g, zero), _mm_unpacklo_epi8(b, zero)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(o + x + 8),
                     half(_mm_unpackhi_epi8(r, zero), _mm_unpackhi_epi8(g, zero), _mm_unpackhi_epi8(b, zero)));
  }
#else
  (void)row;
  (void)w;
  (void)o;
#endif
  return x;
}

}  // namespace detail
}  // namespace segstereo
