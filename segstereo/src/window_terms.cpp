#include "window_terms.hpp"

#include <algorithm>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SEGSTEREO_WINDOW_AVX2 1
#include <immintrin.h>
#endif

namespace segstereo {
namespace detail {

namespace {

// Window index of sample k under the move (kWindowSpan - 1 entries start a pair).
inline std::int32_t WindowIndex(const WindowTermsIn& in, std::size_t k, std::int32_t* dc) {
  const std::int32_t D = in.d[k] + in.sign * (in.t ? in.t[k] : in.tc);
  *dc = std::clamp(D, in.dmin, in.dmax);
  return (*dc >> kWindowFracBits) - in.base[k] + kWindowHalf;
}

}  // namespace

WindowTermsOut WindowTermsReference(const WindowTermsIn& in, std::size_t k0, std::size_t m) {
  WindowTermsOut r;
  std::size_t k = k0;
  for (; k + 8 <= m; k += 8) {
    bool inside = true;
    for (std::size_t q = k; q < k + 8; ++q) {
      std::int32_t dc;
      const std::int32_t j = WindowIndex(in, q, &dc);
      inside = inside && j >= 0 && j <= kWindowSpan - 2;
    }
    if (!inside) break;
    for (std::size_t q = k; q < k + 8; ++q) {
      std::int32_t dc;
      const std::int32_t j = WindowIndex(in, q, &dc);
      const std::int32_t h0 = in.h[q * kWindowSpan + static_cast<std::size_t>(j)];
      const std::int32_t h1 = in.h[q * kWindowSpan + static_cast<std::size_t>(j) + 1];
      if (h0 < 0 || h1 < 0) {
        ++r.out;
        continue;
      }
      // (1 - f) h0 + f h1 in 1/256 units.
      r.sum += (h0 << kWindowFracBits) + (dc & ((1 << kWindowFracBits) - 1)) * (h1 - h0);
    }
  }
  r.done = k;
  return r;
}

#if defined(SEGSTEREO_WINDOW_AVX2)

bool HasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");  // cpuid once; the CPU does not change
  return has;
}

// (A lambda would not inherit the target attribute.)
__attribute__((target("avx2"))) static std::int64_t SumLanes(__m256i v) {
  alignas(32) std::int32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
  std::int64_t s = 0;
  for (const std::int32_t x : lanes) s += x;
  return s;
}

__attribute__((target("avx2"))) WindowTermsOut WindowTermsAvx2(const WindowTermsIn& in, std::size_t k0,
                                                                std::size_t m) {
  const __m256i vmin = _mm256_set1_epi32(in.dmin), vmax = _mm256_set1_epi32(in.dmax);
  const __m256i vhalf = _mm256_set1_epi32(kWindowHalf), vjmax = _mm256_set1_epi32(kWindowSpan - 2);
  const __m256i vfrac = _mm256_set1_epi32((1 << kWindowFracBits) - 1), zero = _mm256_setzero_si256();
  const __m256i vneg = _mm256_set1_epi32(in.sign < 0 ? -1 : 0), vtc = _mm256_set1_epi32(in.tc);
  const __m256i vstep = _mm256_setr_epi32(0, kWindowSpan, 2 * kWindowSpan, 3 * kWindowSpan, 4 * kWindowSpan,
                                          5 * kWindowSpan, 6 * kWindowSpan, 7 * kWindowSpan);
  __m256i acc = zero;
  std::int64_t outs = 0, sum = 0;
  std::size_t k = k0;
  for (; k + 8 <= m; k += 8) {
    // A term is at most 32 << 8: a lane takes 2^16 / 8 of them far below 2^31.
    if (((k - k0) & 0xFFFFu) == 0 && k != k0) {
      sum += SumLanes(acc);
      acc = zero;
    }
    const __m256i tv = in.t ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.t + k)) : vtc;
    // sign * t with sign = +-1: negate by (t ^ -1) - (-1).
    const __m256i off = _mm256_sub_epi32(_mm256_xor_si256(tv, vneg), vneg);
    const __m256i D = _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.d + k)), off);
    const __m256i dc = _mm256_min_epi32(_mm256_max_epi32(D, vmin), vmax);
    const __m256i j = _mm256_sub_epi32(_mm256_add_epi32(_mm256_srai_epi32(dc, kWindowFracBits), vhalf),
                                       _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.base + k)));
    const __m256i bad = _mm256_or_si256(_mm256_cmpgt_epi32(zero, j), _mm256_cmpgt_epi32(j, vjmax));
    if (!_mm256_testz_si256(bad, bad)) break;
    const __m256i idx =
        _mm256_add_epi32(j, _mm256_add_epi32(_mm256_set1_epi32(static_cast<std::int32_t>(k * kWindowSpan)), vstep));
    // Bytes j and j + 1 of each sample's window (and two more, unused).
    const __m256i pr = _mm256_i32gather_epi32(reinterpret_cast<const int*>(in.h), idx, 1);
    const __m256i h0 = _mm256_srai_epi32(_mm256_slli_epi32(pr, 24), 24);  // the first byte, signed
    const __m256i h1 = _mm256_srai_epi32(_mm256_slli_epi32(pr, 16), 24);  // the second
    const __m256i gone = _mm256_cmpgt_epi32(zero, _mm256_or_si256(h0, h1));  // outside the right view
    outs += __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(gone))));
    const __m256i term = _mm256_add_epi32(_mm256_slli_epi32(h0, kWindowFracBits),
                                          _mm256_mullo_epi32(_mm256_and_si256(dc, vfrac), _mm256_sub_epi32(h1, h0)));
    acc = _mm256_add_epi32(acc, _mm256_andnot_si256(gone, term));
  }
  WindowTermsOut r;
  r.sum = sum + SumLanes(acc);
  r.out = outs;
  r.done = k;
  return r;
}

#else

bool HasAvx2() { return false; }

WindowTermsOut WindowTermsAvx2(const WindowTermsIn& in, std::size_t k0, std::size_t m) {
  return WindowTermsReference(in, k0, m);  // never chosen: HasAvx2() is false
}

#endif

}  // namespace detail
}  // namespace segstereo
