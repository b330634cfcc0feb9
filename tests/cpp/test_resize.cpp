#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "segstereo/resize.hpp"

namespace segstereo {
namespace {

const float kInf = std::numeric_limits<float>::infinity();

Image<std::uint8_t> RandomU8(int w, int h, int c, unsigned seed) {
  std::mt19937 rng(seed);
  Image<std::uint8_t> img(w, h, c);
  for (std::size_t i = 0; i < img.size(); ++i) img.data()[i] = static_cast<std::uint8_t>(rng() % 256);
  return img;
}

TEST(Resize, SizesTypesAndChannels) {
  for (int c : {1, 3, 4}) {
    const auto img = RandomU8(7, 5, c, 1);
    for (Interpolation i : {Interpolation::kNearest, Interpolation::kLinear, Interpolation::kCubic,
                            Interpolation::kArea}) {
      const ResizedImage r = Resize(img.view(), 13, 4, i);
      EXPECT_EQ(r.type, PixelType::kU8);
      EXPECT_EQ(r.u8.width(), 13);
      EXPECT_EQ(r.u8.height(), 4);
      EXPECT_EQ(r.u8.channels(), c);
      EXPECT_TRUE(r.u16.empty() && r.f32.empty());
    }
  }
  Image<std::uint16_t> u16(3, 3, 1, 4000);
  const ResizedImage r16 = Resize(u16.view(), 1, 1, Interpolation::kLinear);
  ASSERT_EQ(r16.type, PixelType::kU16);
  EXPECT_EQ(r16.u16.at(0, 0), 4000);  // 16-bit values are not squeezed into 8 bits
  const ResizedImage one = Resize(RandomU8(1, 1, 3, 2).view(), 5, 9, Interpolation::kCubic);
  EXPECT_EQ(one.view().width, 5);
  EXPECT_EQ(one.view().height, 9);
}

// Nearest upscaling by an integer factor is pixel repetition (centre-aligned
// geometry: INTER_NEAREST would be too, but not for odd factors on downscaling).
TEST(Resize, NearestIntegerUpscaleRepeatsPixels) {
  const auto img = RandomU8(5, 4, 3, 3);
  for (int f : {2, 3}) {
    const ResizedImage r = Resize(img.view(), 5 * f, 4 * f, Interpolation::kNearest);
    for (int y = 0; y < 4 * f; ++y)
      for (int x = 0; x < 5 * f; ++x)
        for (int k = 0; k < 3; ++k) ASSERT_EQ(r.u8.at(x, y, k), img.at(x / f, y / f, k)) << x << "," << y;
  }
}

// A horizontal ramp v = x resampled linearly gives (x_out + 0.5) * w_in / w_out - 0.5
// away from the borders: the pixel-centre alignment that makes disparities of
// a resized pair scale by exactly w_out / w_in.
TEST(Resize, LinearIsPixelCentreAligned) {
  const int w = 20, h = 3;
  Image<float> ramp(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) ramp.at(x, y) = static_cast<float>(x);
  const int w_out = 50;
  const ResizedImage r = Resize(ramp.view(), w_out, h, Interpolation::kLinear);
  for (int x = 2; x < w_out - 2; ++x) {
    const double expected = (x + 0.5) * w / w_out - 0.5;
    EXPECT_NEAR(r.f32.at(x, 1), expected, 1e-4) << x;
  }
  // A constant stays constant with every interpolation.
  Image<float> flat(6, 6, 1, 3.25f);
  for (Interpolation i : {Interpolation::kNearest, Interpolation::kLinear, Interpolation::kCubic,
                          Interpolation::kArea}) {
    const ResizedImage c = Resize(flat.view(), 11, 3, i);
    for (std::size_t k = 0; k < c.f32.size(); ++k) ASSERT_NEAR(c.f32.data()[k], 3.25f, 1e-5);
  }
}

TEST(Resize, NonFiniteFloatBecomesInfNeverNaN) {
  Image<float> d(16, 16, 1, 10.0f);
  d.at(3, 3) = kInf;
  d.at(12, 12) = std::numeric_limits<float>::quiet_NaN();
  for (Interpolation i : {Interpolation::kNearest, Interpolation::kLinear, Interpolation::kCubic,
                          Interpolation::kArea}) {
    const ResizedImage r = Resize(d.view(), 32, 32, i);
    int inf_count = 0;
    for (std::size_t k = 0; k < r.f32.size(); ++k) {
      const float v = r.f32.data()[k];
      ASSERT_FALSE(std::isnan(v));
      ASSERT_TRUE(v == kInf || std::abs(v - 10.0f) < 1e-4f) << v;
      inf_count += v == kInf;
    }
    EXPECT_GE(inf_count, 8) << InterpolationName(i);  // both bad samples cover at least 2x2 outputs each
    EXPECT_EQ(r.f32.at(20, 6), 10.0f);                // far from both stays finite
    EXPECT_EQ(r.f32.at(7, 7), kInf);                  // the centre of the inf sample's footprint
  }
}

TEST(Resize, AnyStrideGivesTheSameResult) {
  const auto img = RandomU8(9, 6, 3, 4);
  const ResizedImage a = Resize(img.view(), 14, 10, Interpolation::kCubic);
  // The same pixels bottom-up (negative stride) and with padded rows.
  std::vector<std::uint8_t> flipped(img.size());
  const std::size_t row = 9 * 3;
  for (int y = 0; y < 6; ++y)
    std::copy(img.row(y), img.row(y) + row, flipped.data() + static_cast<std::size_t>(5 - y) * row);
  ImageView neg(flipped.data() + 5 * row, 9, 6, 3, PixelType::kU8, -static_cast<std::ptrdiff_t>(row));
  EXPECT_TRUE(Resize(neg, 14, 10, Interpolation::kCubic).u8 == a.u8);
  std::vector<std::uint8_t> padded(6 * (row + 5));
  for (int y = 0; y < 6; ++y) std::copy(img.row(y), img.row(y) + row, padded.data() + y * (row + 5));
  ImageView pad(padded.data(), 9, 6, 3, PixelType::kU8, static_cast<std::ptrdiff_t>(row + 5));
  EXPECT_TRUE(Resize(pad, 14, 10, Interpolation::kCubic).u8 == a.u8);
}

TEST(Resize, Errors) {
  const auto img = RandomU8(4, 4, 1, 5);
  EXPECT_THROW(Resize(img.view(), 0, 4, Interpolation::kLinear), InvalidArgument);
  EXPECT_THROW(Resize(img.view(), 4, -1, Interpolation::kLinear), InvalidArgument);
  EXPECT_THROW(Resize(ImageView(), 4, 4, Interpolation::kLinear), InvalidArgument);
  Image<std::int32_t> labels(4, 4);
  EXPECT_THROW(Resize(labels.view(), 2, 2, Interpolation::kNearest), TypeMismatch);
  Image<std::uint8_t> two(4, 4, 2);
  EXPECT_THROW(Resize(two.view(), 2, 2, Interpolation::kNearest), TypeMismatch);
  EXPECT_THROW(ParseInterpolation("bilinear"), InvalidArgument);
  for (Interpolation i : {Interpolation::kNearest, Interpolation::kLinear, Interpolation::kCubic,
                          Interpolation::kArea})
    EXPECT_EQ(ParseInterpolation(InterpolationName(i)), i);
}

}  // namespace
}  // namespace segstereo
