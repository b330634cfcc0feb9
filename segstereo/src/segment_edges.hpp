// Internal helpers shared by the streaming segmenter and its reference, so
// that both produce bit-identical results for the one floating-point output
// (the sub-pixel boundary positions). Not a public header.
#pragma once

#include <cstdint>

namespace segstereo::detail {

// Sub-pixel position of the boundary between pixel a = x - 1 (last pixel of
// run A) and pixel b = x (first pixel of run B) of one row: (x - 1) + t with
// t = clamp((mid - g_a) / (g_b - g_a), 0, 1), mid = (mean_A + mean_B) / 2,
// and t = 0.5 when g_a == g_b. g_a, g_b and the run sums are in the same
// (grey) units; mean = sum / n. Compiled once (not inline) so every caller
// gets the same rounding.
float SubPixelEdge(int x, std::int64_t g_a, std::int64_t g_b, std::int64_t sum_a, std::int64_t n_a,
                   std::int64_t sum_b, std::int64_t n_b);

// Number of rows y in [y0, y1] (0 <= y0 <= y1) with y % 2^k == 0.
inline std::int64_t SampleRowCount(std::int64_t y0, std::int64_t y1, int k) {
  return (y1 >> k) - ((y0 + (std::int64_t{1} << k) - 1) >> k) + 1;
}

// A threshold in 8-bit units scaled to an input whose full scale is input_max:
// round(t * input_max / 255), halves up.
inline std::int64_t ScaleThreshold(int t, int input_max) {
  return (static_cast<std::int64_t>(t) * input_max + 127) / 255;
}

}  // namespace segstereo::detail
