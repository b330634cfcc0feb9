// Test helpers for the segmenter tests: images with awkward strides,
// procedural structured images, and exact comparison of segment lists.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/segment.hpp"

namespace segstereo::test {

enum class Layout { kContiguous, kPadded, kFlipped };

inline const char* LayoutName(Layout l) {
  switch (l) {
    case Layout::kContiguous: return "contiguous";
    case Layout::kPadded: return "padded";
    case Layout::kFlipped: return "flipped";
  }
  return "?";
}

// An image in a buffer of its own, viewed with the given row layout. The
// values are written through value(x, y, c) in image coordinates, so every
// layout shows the same picture.
struct TestImage {
  std::vector<std::uint8_t> buffer;
  ImageView view;
  int max_value = 255;
};

inline TestImage MakeImage(int w, int h, int c, PixelType type, Layout layout,
                           const std::function<int(int, int, int)>& value) {
  TestImage t;
  const std::size_t bps = BytesPerSample(type);
  const std::ptrdiff_t row_bytes = static_cast<std::ptrdiff_t>(w) * c * static_cast<std::ptrdiff_t>(bps);
  // Padding of 5 samples: an odd byte pitch for uint8, still sample-aligned for uint16.
  const std::ptrdiff_t stride =
      layout == Layout::kPadded ? row_bytes + 5 * static_cast<std::ptrdiff_t>(bps) : row_bytes;
  t.buffer.assign(static_cast<std::size_t>(stride * h + 16), 0);
  std::uint8_t* base = t.buffer.data();
  std::uint8_t* row0 = layout == Layout::kFlipped ? base + stride * (h - 1) : base;
  const std::ptrdiff_t s = layout == Layout::kFlipped ? -stride : stride;
  t.max_value = type == PixelType::kU8 ? 255 : 65535;
  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = row0 + s * y;
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < c; ++ch) {
        const int v = std::max(0, std::min(t.max_value, value(x, y, ch)));
        if (type == PixelType::kU8) {
          row[x * c + ch] = static_cast<std::uint8_t>(v);
        } else {
          const std::uint16_t u = static_cast<std::uint16_t>(v);
          std::memcpy(row + (static_cast<std::size_t>(x) * c + ch) * 2, &u, 2);
        }
      }
  }
  t.view = ImageView(row0, w, h, c, type, s);
  return t;
}

// A stateless pseudo-random value per pixel: the same picture however often it is drawn.
inline std::uint32_t Hash(std::uint32_t seed, int x, int y, int c) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 1) ^
                    (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 24) ^
                    (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c)) << 50);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return static_cast<std::uint32_t>(h);
}

// Piecewise-constant random blobs plus noise: realistic merges and splits.
inline std::function<int(int, int, int)> BlobsAndNoise(std::uint32_t seed, int w, int h, int max_value,
                                                       int noise) {
  std::mt19937 rng(seed);
  const int blobs = 3 + static_cast<int>(rng() % 6);
  struct Blob { double cx, cy, r; int v[4]; };
  std::vector<Blob> b;
  for (int i = 0; i < blobs; ++i) {
    Blob bl;
    bl.cx = std::uniform_real_distribution<double>(0, w)(rng);
    bl.cy = std::uniform_real_distribution<double>(0, h)(rng);
    bl.r = std::uniform_real_distribution<double>(1, std::max(2, (w + h) / 3))(rng);
    for (int& v : bl.v) v = static_cast<int>(rng() % static_cast<unsigned>(max_value + 1));
    b.push_back(bl);
  }
  return [b, seed, noise, max_value](int x, int y, int c) {
    int v = max_value / 2;
    for (const Blob& bl : b)
      if ((x - bl.cx) * (x - bl.cx) + (y - bl.cy) * (y - bl.cy) < bl.r * bl.r) v = bl.v[c];
    if (noise > 0) v += static_cast<int>(Hash(seed, x, y, c) % static_cast<unsigned>(2 * noise + 1)) - noise;
    return v;
  };
}

// Compares two segment lists field by field (floats exactly).
inline void ExpectSameSegments(const std::vector<Segment>& a, const std::vector<Segment>& b,
                               const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Segment& s = a[i];
    const Segment& t = b[i];
    const std::string at = what + ", segment " + std::to_string(i);
    ASSERT_EQ(s.id, t.id) << at;
    ASSERT_EQ(s.y0, t.y0) << at;
    ASSERT_EQ(s.y1, t.y1) << at;
    ASSERT_EQ(s.x_min, t.x_min) << at;
    ASSERT_EQ(s.x_max, t.x_max) << at;
    ASSERT_EQ(s.area, t.area) << at;
    ASSERT_EQ(s.channels, t.channels) << at;
    ASSERT_EQ(s.sum, t.sum) << at;
    ASSERT_EQ(s.sum_sq, t.sum_sq) << at;
    ASSERT_EQ(s.sum_x, t.sum_x) << at;
    ASSERT_EQ(s.sum_y, t.sum_y) << at;
    ASSERT_EQ(s.run_count, t.run_count) << at;
    ASSERT_EQ(s.small, t.small) << at;
    ASSERT_EQ(s.sample_stride, t.sample_stride) << at;
    ASSERT_EQ(s.edges.size(), t.edges.size()) << at;
    for (std::size_t e = 0; e < s.edges.size(); ++e) {
      ASSERT_EQ(s.edges[e].y, t.edges[e].y) << at << " edge " << e;
      ASSERT_EQ(s.edges[e].x_left, t.edges[e].x_left) << at << " edge " << e;
      ASSERT_EQ(s.edges[e].x_right, t.edges[e].x_right) << at << " edge " << e;
      ASSERT_EQ(s.edges[e].left, t.edges[e].left) << at << " edge " << e;    // bit-identical floats
      ASSERT_EQ(s.edges[e].right, t.edges[e].right) << at << " edge " << e;
    }
    ASSERT_EQ(s.earlier_neighbours, t.earlier_neighbours) << at;
    ASSERT_EQ(s.spans.size(), t.spans.size()) << at;
    for (std::size_t k = 0; k < s.spans.size(); ++k) {
      ASSERT_EQ(s.spans[k].y, t.spans[k].y) << at << " span " << k;
      ASSERT_EQ(s.spans[k].x0, t.spans[k].x0) << at << " span " << k;
      ASSERT_EQ(s.spans[k].x1, t.spans[k].x1) << at << " span " << k;
    }
  }
}

inline std::string DataRoot() {
  const char* env = std::getenv("SEGSTEREO_DATA");
  return env ? std::string(env) : std::string();
}

}  // namespace segstereo::test
