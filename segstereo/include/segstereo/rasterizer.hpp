// Dense output: paints each segment's spans with its plane (sub-pixel by
// construction), or with a per-segment value.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/plane_fit.hpp"
#include "segstereo/segment.hpp"
#include "segstereo/span_table.hpp"
#include "segstereo/threads.hpp"

namespace segstereo {

struct RasterOptions {
  // Painted disparities are clamped to [min_disparity, max_disparity]
  // (a plane extrapolated over a filled segment must not leave the search
  // range). max_disparity = +inf: no upper clamp.
  double min_disparity = 0.0;
  double max_disparity = std::numeric_limits<double>::infinity();

  void Check() const;
};

// Disparity at pixel centres, +inf for pixels of segments without a valid
// plane. Segments need their spans (SegmenterOptions::keep_spans).
// planes[i] belongs to segments[i] (table entry i). Where segments overlap
// the later one wins. threads >= 2 paints bands of rows in parallel (at most
// one per row); the image does not depend on it. threads in [1, kMaxThreads]
// (threads.hpp).
DisparityImage PaintDisparity(const SpanTable& table, const std::vector<Plane>& planes, int width, int height,
                              const RasterOptions& options, int threads = 1);
// The same into *out, whose storage is reused when it is large enough (a
// caller painting frame after frame gets no fresh pages). The inputs are
// checked before *out is touched.
void PaintDisparity(const SpanTable& table, const std::vector<Plane>& planes, int width, int height,
                    const RasterOptions& options, int threads, DisparityImage* out);
// The same with entry i painted with planes[plane_of[i]] (e.g. each segment
// with its group's plane, without a plane per segment; the matcher paints
// so). Every plane_of value must index planes, else InvalidArgument.
void PaintDisparity(const SpanTable& table, const std::vector<std::int32_t>& plane_of, const std::vector<Plane>& planes,
                    int width, int height, const RasterOptions& options, int threads, DisparityImage* out);
DisparityImage PaintDisparity(const std::vector<Segment>& segments, const std::vector<Plane>& planes, int width,
                              int height, const RasterOptions& options, int threads = 1);

// Paints a per-segment float value (e.g. confidence); `fill` elsewhere.
Image<float> PaintSegmentValues(const SpanTable& table, const std::vector<float>& values, int width, int height,
                                float fill);
Image<float> PaintSegmentValues(const std::vector<Segment>& segments, const std::vector<float>& values, int width,
                                int height, float fill);

// (Segment ids per pixel: PaintLabels in segmenter.hpp.)

}  // namespace segstereo
