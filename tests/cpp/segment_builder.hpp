// Test helper: builds Segment descriptors directly from spans, following the
// rules of segment.hpp (edge samples at power-of-two strides, at most 2K),
// so matcher stages can be tested without the segmenter.
#pragma once

#include <algorithm>
#include <map>
#include <vector>

#include "segstereo/segment.hpp"

namespace segstereo::testing {

inline int StrideFor(int y0, int y1, int k) {
  int s = 1;
  for (;;) {
    const int first = (y0 + s - 1) / s * s;
    const int count = first > y1 ? 0 : (y1 - first) / s + 1;
    if (count <= 2 * k) return s;
    s *= 2;
  }
}

inline Segment MakeSegment(std::int32_t id, std::vector<Span> spans, std::array<double, 3> colour, int channels = 3,
                           int k = 8) {
  Segment s;
  s.id = id;
  s.channels = channels;
  std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) {
    return a.y != b.y ? a.y < b.y : a.x0 < b.x0;
  });
  s.y0 = spans.front().y;
  s.y1 = spans.back().y;
  s.x_min = spans.front().x0;
  s.x_max = spans.front().x1 - 1;
  std::map<int, std::pair<int, int>> rows;
  for (const Span& sp : spans) {
    const int n = sp.x1 - sp.x0;
    s.area += n;
    s.x_min = std::min(s.x_min, sp.x0);
    s.x_max = std::max(s.x_max, sp.x1 - 1);
    s.sum_y += static_cast<std::int64_t>(sp.y) * n;
    s.sum_x += static_cast<std::int64_t>(sp.x0 + sp.x1 - 1) * n / 2;
    auto it = rows.find(sp.y);
    if (it == rows.end())
      rows[sp.y] = {sp.x0, sp.x1 - 1};
    else
      it->second = {std::min(it->second.first, sp.x0), std::max(it->second.second, sp.x1 - 1)};
  }
  for (int c = 0; c < channels; ++c) {
    s.sum[c] = static_cast<std::int64_t>(colour[c] * static_cast<double>(s.area));
    s.sum_sq[c] = static_cast<std::int64_t>(colour[c] * colour[c] * static_cast<double>(s.area));
  }
  s.run_count = static_cast<std::int32_t>(spans.size());
  s.sample_stride = StrideFor(s.y0, s.y1, k);
  for (const auto& [y, ext] : rows)
    if (y % s.sample_stride == 0)
      s.edges.push_back({y, ext.first, ext.second, static_cast<float>(ext.first - 0.5),
                         static_cast<float>(ext.second + 0.5)});
  s.spans = std::move(spans);
  return s;
}

// A rectangle [x0, x1) x [y0, y1].
inline Segment Rect(std::int32_t id, int x0, int x1, int y0, int y1, std::array<double, 3> colour, int k = 8) {
  std::vector<Span> spans;
  for (int y = y0; y <= y1; ++y) spans.push_back({y, x0, x1});
  return MakeSegment(id, spans, colour, 3, k);
}

}  // namespace segstereo::testing
