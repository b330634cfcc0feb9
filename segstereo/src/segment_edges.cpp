#include "segment_edges.hpp"

#include <algorithm>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace segstereo::detail {

float SubPixelEdge(int x, std::int64_t g_a, std::int64_t g_b, std::int64_t sum_a, std::int64_t n_a,
                   std::int64_t sum_b, std::int64_t n_b) {
  double t = 0.5;
  if (g_a != g_b) {
    const double mean_a = static_cast<double>(sum_a) / static_cast<double>(n_a);
    const double mean_b = static_cast<double>(sum_b) / static_cast<double>(n_b);
    const double mid = 0.5 * (mean_a + mean_b);
    t = (mid - static_cast<double>(g_a)) / static_cast<double>(g_b - g_a);
#if defined(__SSE2__)
    // maxsd / minsd compute exactly t > 0 ? t : 0 and t < 1 ? t : 1 (the
    // plain expressions compile to a branch, and which side is taken is
    // data-dependent). t is never NaN here.
    __m128d v = _mm_set_sd(t);
    v = _mm_max_sd(v, _mm_setzero_pd());
    v = _mm_min_sd(v, _mm_set_sd(1.0));
    t = _mm_cvtsd_f64(v);
#else
    t = t > 0.0 ? t : 0.0;
    t = t < 1.0 ? t : 1.0;
#endif
  }
  return static_cast<float>(static_cast<double>(x - 1) + t);
}

}  // namespace segstereo::detail
