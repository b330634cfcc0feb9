// Helpers of the hardware-model tests: small images, the software
// segmenter in the hardware configuration, stream comparison.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "segstereo/hdl/options.hpp"
#include "segstereo/hdl/simulator.hpp"
#include "segstereo/image.hpp"
#include "segstereo/segmenter.hpp"

namespace segstereo::hwtest {

// A contiguous w x h x c uint8 image from value(x, y, c).
inline Image<std::uint8_t> MakeU8(int w, int h, int c, const std::function<int(int, int, int)>& value) {
  Image<std::uint8_t> img(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) img.at(x, y, k) = static_cast<std::uint8_t>(std::clamp(value(x, y, k), 0, 255));
  return img;
}

inline Image<std::uint8_t> Noise(int w, int h, int c, unsigned seed, int lo = 0, int hi = 255) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(lo, hi);
  return MakeU8(w, h, c, [&](int, int, int) { return d(rng); });
}

// The options of a simulation that keeps its segments.
inline hdl::HwOptions KeepOptions(hdl::HwOptions o = hdl::HwOptions{}) {
  o.keep_segments = true;
  return o;
}

// The software segmenter's stream for the hardware's options on this frame
// (the min_segment_area the matcher would use).
inline std::vector<Segment> SoftwareStream(const ImageView& v, const hdl::HwOptions& o) {
  SegmenterOptions so = o.segmenter;
  so.min_segment_area = hdl::MatcherMinArea(o, v.width, v.height);
  return SegmentImage(v, so).segments;
}

// Every integer field the hardware produces, in emission order.
inline void ExpectSameStream(const std::vector<Segment>& hw, const std::vector<Segment>& sw, const std::string& what) {
  ASSERT_EQ(hw.size(), sw.size()) << what;
  for (std::size_t i = 0; i < hw.size(); ++i) {
    const Segment& a = hw[i];
    const Segment& b = sw[i];
    SCOPED_TRACE(what + ", segment " + std::to_string(i));
    ASSERT_EQ(a.id, b.id);
    ASSERT_EQ(a.y0, b.y0);
    ASSERT_EQ(a.y1, b.y1);
    ASSERT_EQ(a.x_min, b.x_min);
    ASSERT_EQ(a.x_max, b.x_max);
    ASSERT_EQ(a.area, b.area);
    ASSERT_EQ(a.channels, b.channels);
    for (int c = 0; c < b.channels; ++c) {
      ASSERT_EQ(a.sum[static_cast<std::size_t>(c)], b.sum[static_cast<std::size_t>(c)]);
      ASSERT_EQ(a.sum_sq[static_cast<std::size_t>(c)], b.sum_sq[static_cast<std::size_t>(c)]);
    }
    ASSERT_EQ(a.sum_x, b.sum_x);
    ASSERT_EQ(a.sum_y, b.sum_y);
    ASSERT_EQ(a.run_count, b.run_count);
    ASSERT_EQ(a.small, b.small);
  }
}

}  // namespace segstereo::hwtest
