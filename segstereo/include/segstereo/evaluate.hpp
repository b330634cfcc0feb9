// Disparity accuracy metrics (Middlebury v3 and KITTI). Exact definitions,
// including the quantile method and the full-resolution units, are in
// docs/METRICS.md; the short version is in the comments below.
#pragma once

#include <cstdint>

#include "segstereo/errors.hpp"
#include "segstereo/image.hpp"

namespace segstereo {

struct EvalOptions {
  // Resolution of the evaluated disparity relative to the full-resolution
  // dataset (1 = full, 0.5 = half, 0.25 = quarter). Only used when
  // full_resolution_units is true. Range (0, 1e3], finite.
  double scale = 1.0;
  // false: thresholds (0.5, 1, 2, 4 px; D1's 3 px) and avgerr/rms/A* are in
  // the evaluated image's own pixels. true: every absolute error is multiplied
  // by 1/scale first (Middlebury's web table: a quarter-size result's errors
  // are counted x4), so thresholds, avgerr, rms and A* are in full-resolution
  // pixels. D1's relative test (error > 5 % of gt) is scale-free and unchanged.
  bool full_resolution_units = false;

  // Throws InvalidArgument naming the field when out of range.
  void Check() const;
};

// All percentages are of the evaluated pixels (0..100); NaN when nothing is
// evaluated. Errors e = |d - gt| are computed in double, multiplied by
// 1/scale when full_resolution_units is set.
struct EvalResult {
  double bad0_5 = 0;   // % of evaluated pixels with e > 0.5 or an invalid prediction
  double bad1_0 = 0;   // % with e > 1 or invalid
  double bad2_0 = 0;   // % with e > 2 or invalid
  double bad4_0 = 0;   // % with e > 4 or invalid
  double invalid = 0;  // % with an invalid (non-finite) prediction
  double density = 0;  // % with a valid prediction (= 100 - invalid)
  double avgerr = 0;   // mean of e over evaluated pixels with a valid prediction (NaN if none)
  double rms = 0;      // sqrt(mean of e^2) over the same pixels (NaN if none)
  double a50 = 0;      // error quantiles over the same pixels (NaN if none):
  double a90 = 0;      //   A_p = the k-th smallest error, k = ceil(p * n_valid / 100)
  double a95 = 0;      //   (lower nearest rank; numpy: np.sort(e)[(p * n + 99) // 100 - 1])
  double a99 = 0;
  double d1 = 0;       // KITTI D1: % with (e > 3 px and |d - gt| > 0.05 * |gt|) or invalid
  std::int64_t n = 0;        // evaluated pixels: finite gt, and mask == 255 when a mask is given
  std::int64_t n_valid = 0;  // evaluated pixels with a finite prediction
};

// Scores `disparity` against `gt` (both float32, 1 channel, same size, any
// stride). `mask` is optional (an empty ImageView means none); when given it
// is uint8 with 1 channel and the same size, and only pixels with value 255
// are evaluated (Middlebury masks: 255 non-occluded, 128 occluded, 0 no gt).
// Its values must be 0, 128 or 255: any other (a 0/1 mask would evaluate
// nothing) is an InvalidArgument naming the values found.
// Pixels with non-finite gt are never evaluated. A non-finite prediction
// (+inf, NaN, -inf) is invalid. Throws TypeMismatch for wrong types or
// channels, InvalidArgument for empty inputs or size mismatches.
EvalResult Evaluate(const ImageView& disparity, const ImageView& gt, const ImageView& mask,
                    const EvalOptions& options = EvalOptions());

}  // namespace segstereo
