// Optional refinement: per pixel, a census cost in a small window of
// disparities d0 + delta (delta in -radius..radius) around the segment plane's
// value d0, aggregated over a small box, winner-takes-all and a sub-pixel
// parabola. Work is O(pixels * (2*radius + 2)), independent of the full
// disparity range; it streams rows (memory O(width * window * radius)).
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "segstereo/census.hpp"
#include "segstereo/image.hpp"

namespace segstereo {

struct RefinerOptions {
  // Offsets searched around the plane, in pixels of disparity:
  // -radius..radius. [1, kMaxRadius]: the refinement is local (the plane is
  // already close), and its row buffers hold window * width * (2*radius + 1)
  // int64 costs (64 KiB per image column at both bounds).
  int radius = 2;
  static constexpr int kMaxRadius = 64;
  // Census comparison pattern (see census.hpp: dense5x5, dense7x7, dense9x7, sparse9x7).
  std::string pattern = "dense7x7";
  // Aggregation box (odd, pixels); 1 = no aggregation. [1, kMaxWindow]
  // (the buffers above grow with it).
  int window = 5;
  static constexpr int kMaxWindow = 63;
  // The refined value replaces the plane's only when the best offset is
  // inside the searched window (not at +-radius) and the cost curve has a
  // margin: (second lowest cost at least 2 offsets away - lowest) per pixel
  // and per comparison >= min_margin. [0, 1].
  double min_margin = 0.08;
  // Parabola through the lowest cost and its neighbours.
  bool subpixel = true;
  // Refined values are clamped to this range.
  double min_disparity = 0.0;
  double max_disparity = std::numeric_limits<double>::infinity();

  void Check() const;
};

struct RefinerStats {
  std::int64_t pixels = 0;     // pixels with a finite plane value
  std::int64_t refined = 0;    // replaced by the census minimum
  std::int64_t at_edge = 0;    // minimum at +-radius: plane kept
  std::int64_t ambiguous = 0;  // below min_margin: plane kept
  std::int64_t outside = 0;    // search window leaves the right view: plane kept
};

// Refines `coarse` (the left view's plane disparities, +inf where none)
// against the two views. Pixels with +inf stay +inf.
DisparityImage RefineDisparity(const ImageView& left, const ImageView& right, const DisparityImage& coarse,
                               const RefinerOptions& options, RefinerStats* stats = nullptr);

// Oracle for tests: the same decisions computed pixel by pixel straight from
// the definitions (whole-image grey, per-pixel census, explicit window sums).
DisparityImage RefineDisparityReference(const ImageView& left, const ImageView& right, const DisparityImage& coarse,
                                        const RefinerOptions& options);

}  // namespace segstereo
