#include "segstereo/rasterizer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "segstereo/errors.hpp"
#include "parallel.hpp"

namespace segstereo {

void RasterOptions::Check() const {
  if (!std::isfinite(min_disparity))
    throw InvalidArgument("RasterOptions.min_disparity must be finite, got " + std::to_string(min_disparity));
  if (std::isnan(max_disparity) || max_disparity < min_disparity)
    throw InvalidArgument("RasterOptions.max_disparity must be >= min_disparity");
}

namespace {

void CheckSpan(const Span& s, int width, int height, std::int32_t id) {
  if (s.y < 0 || s.y >= height || s.x0 < 0 || s.x1 > width || s.x0 >= s.x1)
    throw InvalidArgument("rasterizer: segment " + std::to_string(id) + " has span (y=" + std::to_string(s.y) +
                          ", x0=" + std::to_string(s.x0) + ", x1=" + std::to_string(s.x1) +
                          ") outside the " + std::to_string(width) + "x" + std::to_string(height) + " image");
}

void CheckSizes(std::size_t segments, std::size_t values, const char* what) {
  if (segments != values)
    throw InvalidArgument(std::string("rasterizer: ") + what + " has " + std::to_string(values) +
                          " entries for " + std::to_string(segments) + " segments");
}

}  // namespace

namespace {

// Entry i painted with plane_of(i) (null: no plane).
template <class PlaneOf>
void Paint(const SpanTable& table, const PlaneOf& plane_of, int width, int height, const RasterOptions& options,
           int threads, DisparityImage* out_image) {
  if (out_image == nullptr) throw InvalidArgument("PaintDisparity: out is null");
  options.Check();
  table.Check();
  if (threads < 1 || threads > kMaxThreads)
    throw InvalidArgument("PaintDisparity: threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                          std::to_string(threads));
  // The painted spans checked once, before the bands skip segments by their rows.
  for (std::size_t i = 0; i < table.size(); ++i)
    if (plane_of(i).valid)
      for (const Span* s = table.begin(i); s != table.end(i); ++s) CheckSpan(*s, width, height, static_cast<std::int32_t>(i));
  // (Reset keeps the image's storage when it is large enough.)
  DisparityImage& out = *out_image;
  out.Reset(width, height, 1, std::numeric_limits<float>::infinity());
  const double lo = options.min_disparity, hi = options.max_disparity;
  // Threads paint bands of rows: each walks the segments whose rows meet its
  // band and paints their spans in the band, so any input (even overlapping
  // segments, where the later one wins) gives the one-thread image.
  const int bands = std::max(1, std::min(threads, height));
  detail::ParallelFor(bands, static_cast<std::size_t>(bands), [&](std::size_t b0, std::size_t b1, std::size_t) {
    for (std::size_t b = b0; b < b1; ++b) {
      const int y0 = static_cast<int>(static_cast<std::int64_t>(height) * static_cast<std::int64_t>(b) / bands);
      const int y1 = static_cast<int>(static_cast<std::int64_t>(height) * static_cast<std::int64_t>(b + 1) / bands);
      for (std::size_t i = 0; i < table.size(); ++i) {
        if (table.y1[i] < y0 || table.y0[i] >= y1) continue;
        const Plane& p = plane_of(i);
        if (!p.valid) continue;
        for (const Span* s = table.begin(i); s != table.end(i); ++s) {
          if (s->y < y0 || s->y >= y1) continue;
          float* row = out.row(s->y);
          // Incremental evaluation along the span would accumulate rounding;
          // a*x + (b*y + c) per pixel is exact enough and still vectorises.
          const double base = p.b * s->y + p.c;
          for (int x = s->x0; x < s->x1; ++x) row[x] = static_cast<float>(std::clamp(p.a * x + base, lo, hi));
        }
      }
    }
  });
}

}  // namespace

void PaintDisparity(const SpanTable& table, const std::vector<Plane>& planes, int width, int height,
                    const RasterOptions& options, int threads, DisparityImage* out_image) {
  CheckSizes(table.size(), planes.size(), "planes");
  Paint(table, [&](std::size_t i) -> const Plane& { return planes[i]; }, width, height, options, threads, out_image);
}

void PaintDisparity(const SpanTable& table, const std::vector<std::int32_t>& plane_of, const std::vector<Plane>& planes,
                    int width, int height, const RasterOptions& options, int threads, DisparityImage* out_image) {
  CheckSizes(table.size(), plane_of.size(), "plane_of");
  for (std::size_t i = 0; i < plane_of.size(); ++i)
    if (plane_of[i] < 0 || static_cast<std::size_t>(plane_of[i]) >= planes.size())
      throw InvalidArgument("PaintDisparity: plane_of[" + std::to_string(i) + "] = " + std::to_string(plane_of[i]) +
                            " is not one of the " + std::to_string(planes.size()) + " planes");
  Paint(table, [&](std::size_t i) -> const Plane& { return planes[static_cast<std::size_t>(plane_of[i])]; }, width,
        height, options, threads, out_image);
}

DisparityImage PaintDisparity(const SpanTable& table, const std::vector<Plane>& planes, int width, int height,
                              const RasterOptions& options, int threads) {
  DisparityImage out;
  PaintDisparity(table, planes, width, height, options, threads, &out);
  return out;
}

DisparityImage PaintDisparity(const std::vector<Segment>& segments, const std::vector<Plane>& planes, int width,
                              int height, const RasterOptions& options, int threads) {
  CheckSizes(segments.size(), planes.size(), "planes");
  return PaintDisparity(MakeSpanTable(segments), planes, width, height, options, threads);
}

Image<float> PaintSegmentValues(const SpanTable& table, const std::vector<float>& values, int width, int height,
                                float fill) {
  table.Check();
  CheckSizes(table.size(), values.size(), "values");
  Image<float> out(width, height, 1, fill);
  for (std::size_t i = 0; i < table.size(); ++i)
    for (const Span* s = table.begin(i); s != table.end(i); ++s) {
      CheckSpan(*s, width, height, static_cast<std::int32_t>(i));
      std::fill(out.row(s->y) + s->x0, out.row(s->y) + s->x1, values[i]);
    }
  return out;
}

Image<float> PaintSegmentValues(const std::vector<Segment>& segments, const std::vector<float>& values, int width,
                                int height, float fill) {
  CheckSizes(segments.size(), values.size(), "values");
  return PaintSegmentValues(MakeSpanTable(segments), values, width, height, fill);
}

}  // namespace segstereo
