#include "segment_edges.hpp"

#include <algorithm>

namespace segstereo::detail {

float SubPixelEdge(int x, std::int64_t g_a, std::int64_t g_b, std::int64_t sum_a, std::int64_t n_a,
                   std::int64_t sum_b, std::int64_t n_b) {
  double t = 0.5;
  if (g_a != g_b) {
    const double mean_a = static_cast<double>(sum_a) / static_cast<double>(n_a);
    const double mean_b = static_cast<double>(sum_b) / static_cast<double>(n_b);
    const double mid = 0.5 * (mean_a + mean_b);
    t = (mid - static_cast<double>(g_a)) / static_cast<double>(g_b - g_a);
    t = t > 0.0 ? t : 0.0;  // maxsd / minsd: no branch (t is never NaN here)
    t = t < 1.0 ? t : 1.0;
  }
  return static_cast<float>(static_cast<double>(x - 1) + t);
}

}  // namespace segstereo::detail
