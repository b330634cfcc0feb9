// The OpenCV StereoSGBM baseline (Hirschmüller's semi-global matching with
// block costs), wrapped so that it speaks segstereo's conventions: any of our
// image types in, float32 disparity with +inf invalid out, single thread.
#pragma once

#include <cstdint>

#include "segstereo/errors.hpp"
#include "segstereo/image.hpp"

namespace segstereo {

enum class SgbmMode : std::uint8_t {
  kSgbm,      // cv::StereoSGBM::MODE_SGBM: 5 path directions, single pass (the default)
  kHH,        // MODE_HH: full 8 directions, two passes, more memory
  kSgbm3Way,  // MODE_SGBM_3WAY: 3 directions, faster, a little less accurate
  kHH4,       // MODE_HH4: 4 directions
};

struct SgbmOptions {
  // Number of disparities searched [px], >= 1. OpenCV needs a multiple of 16,
  // so it is rounded up (numDisparities = 16 * ceil(ndisp / 16)); the search
  // covers min_disparity .. min_disparity + numDisparities - 1.
  int ndisp = 64;
  // Smallest disparity searched [px]; any integer (negative for verging rigs).
  int min_disparity = 0;
  // Matching block side [px], odd, 1..255. 5 is a good single-pass choice on
  // Middlebury 2014 Q/H (see docs/API_IO.md for the measurements).
  int block_size = 5;
  // Smoothness penalties for a 1-px and a larger disparity change. 0 derives
  // them as OpenCV's documentation suggests: P1 = 8 * cn * block_size^2,
  // P2 = 32 * cn * block_size^2 (cn = channels, 1 or 3). When given, both must
  // be >= 0 and P2 > P1 (an OpenCV requirement) once derived.
  int p1 = 0;
  int p2 = 0;
  // Margin [%] by which the best cost must beat the second best, 0..100 (0 off).
  int uniqueness_ratio = 10;
  // Maximum left-right disparity difference [px] allowed by OpenCV's
  // left-right check; < 0 disables the check.
  int disp12_max_diff = 1;
  // Speckle filter: connected regions of at most this many pixels whose
  // disparities vary by at most speckle_range px are invalidated. 0 disables.
  int speckle_window_size = 100;  // pixels, >= 0
  int speckle_range = 2;          // px, >= 0 (OpenCV multiplies it by 16 internally)
  // Clipping of the x-derivative prefilter, 1..63.
  int pre_filter_cap = 63;
  // Path aggregation mode.
  SgbmMode mode = SgbmMode::kSgbm;
  // OpenCV never matches the leftmost min_disparity + numDisparities columns
  // (their full range would leave the right image). When true, both images are
  // padded on the left with that many replicated border columns first, so
  // those pixels get a disparity whenever their match lies inside the right
  // image; the padding is cropped off again. False gives plain OpenCV output.
  bool pad_left = true;

  // Throws InvalidArgument naming the field when out of range.
  void Check() const;
  // The numDisparities passed to OpenCV (ndisp rounded up to a multiple of 16).
  int NumDisparities() const;
};

// Runs cv::StereoSGBM on a rectified pair (left is the reference). Inputs:
// uint8 or uint16, 1, 3 or 4 channels (alpha dropped), any row stride, both
// the same size, type and channel count. uint16 pairs are mapped to 8 bit with
// one factor for both images, 255 / max(max(left), max(right)), rounded, so
// that 12-bit data in 16-bit containers keeps its full range and the two
// images stay photometrically consistent. Channel order does not matter to
// SGBM (per-channel costs are summed). Runs on one OpenCV thread: OpenCV's
// process-wide cv::setNumThreads(1) holds while any RunSgbm call runs, and the
// previous cv::getNumThreads() is restored when the last concurrent call
// returns (also on exceptions). Output: float32 disparity (OpenCV's fixed
// point / 16), +inf where OpenCV reports no match.
DisparityImage RunSgbm(const ImageView& left, const ImageView& right, const SgbmOptions& options = SgbmOptions());

// cv::StereoSGBM as a user calls it, for measuring OpenCV's own time and
// memory (benchmarks/speed_vs_sgbm.py): RunSgbm's conversions (8-bit copies
// of the views, the left padding, the float32 output) cost as much memory as
// SGBM itself at 6 MP, so they must not count as SGBM's. The views are
// passed to OpenCV without a copy (uint8, 1 or 3 channels, rows of any
// stride), nothing is padded, and OpenCV's own int16 output (disparity * 16;
// (min_disparity - 1) * 16 where there is no match; the leftmost
// min_disparity + NumDisparities() columns never match) is written into
// out[0 .. height) rows of out_stride bytes, which the caller owns. One
// OpenCV thread, as RunSgbm. Throws InvalidArgument for pad_left (this call
// does not pad) and TypeMismatch for other input types.
void RunOpenCvSgbm(const ImageView& left, const ImageView& right, const SgbmOptions& options, std::int16_t* out,
                   std::ptrdiff_t out_stride);

}  // namespace segstereo
