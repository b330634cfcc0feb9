#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "segstereo/image.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

using testing::ExpectThrowWith;

TEST(Image, ConstructsFilledAndIndexes) {
  Image<std::uint16_t> img(5, 3, 2, 7);
  EXPECT_EQ(img.width(), 5);
  EXPECT_EQ(img.height(), 3);
  EXPECT_EQ(img.channels(), 2);
  EXPECT_EQ(img.size(), 30u);
  EXPECT_EQ(img.at(4, 2, 1), 7);
  img.at(1, 2, 0) = 9;
  EXPECT_EQ(img.row(2)[2], 9);
  EXPECT_EQ(img.stride_bytes(), 5 * 2 * 2);
}

TEST(Image, RejectsNegativeSize) {
  EXPECT_THROW(Image<float>(-1, 3), InvalidArgument);
  EXPECT_THROW(Image<float>(3, 3, 0), InvalidArgument);
}

TEST(ImageView, NegativeStrideReadsFlippedRows) {
  Image<std::uint8_t> img(3, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 3; ++x) img.at(x, y) = static_cast<std::uint8_t>(10 * y + x);
  // A vertically flipped view: starts at the last row and walks up.
  ImageView flipped(img.row(3), 3, 4, 1, PixelType::kU8, -img.stride_bytes());
  Image<std::uint8_t> copy = CopyToImage<std::uint8_t>(flipped);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 3; ++x) EXPECT_EQ(copy.at(x, y), img.at(x, 3 - y));
}

TEST(ImageView, CheckInputImageNamesTheProblem) {
  Image<std::uint8_t> ok(4, 4, 3);
  EXPECT_NO_THROW(CheckInputImage(ok.view(), "left"));
  Image<float> f(4, 4);
  try {
    CheckInputImage(f.view(), "left");
    FAIL() << "float image accepted";
  } catch (const TypeMismatch& e) {
    EXPECT_NE(std::string(e.what()).find("float32"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("left"), std::string::npos);
  }
  Image<std::uint8_t> two(4, 4, 2);
  EXPECT_THROW(CheckInputImage(two.view(), "left"), TypeMismatch);
  Image<std::uint8_t> empty;
  EXPECT_THROW(CheckInputImage(empty.view(), "left"), InvalidArgument);
  ImageView short_stride(ok.data(), 4, 4, 3, PixelType::kU8, 5);
  EXPECT_THROW(CheckInputImage(short_stride, "left"), InvalidArgument);
}

TEST(Image, FloatToU16ScalesExactlyAndNamesBadSamples) {
  Image<float> f(4, 2, 3);
  for (int u = 0; u < 24; ++u) f.data()[u] = static_cast<float>(u * 11) / 255.0f;  // 8-bit values as float
  f.at(3, 1, 2) = 1.0f;
  Image<std::uint16_t> g = FloatToU16(f.view(), "left");
  ASSERT_EQ(g.width(), 4);
  ASSERT_EQ(g.height(), 2);
  ASSERT_EQ(g.channels(), 3);
  for (int u = 0; u < 23; ++u) EXPECT_EQ(g.data()[u], u * 11 * 257) << u;  // u / 255 -> u * 257
  EXPECT_EQ(g.at(3, 1, 2), 65535);
  Image<float> half(1, 1, 1, 0.5f);
  EXPECT_EQ(FloatToU16(half.view(), "x").data()[0], 32768);  // 32767.5 rounds half away from zero

  // Rows of any stride, unaligned too: a float view one byte into a buffer.
  std::vector<std::uint8_t> buf(1 + 2 * 20);
  const float row[2][2] = {{0.0f, 0.25f}, {0.75f, 1.0f}};
  for (int y = 0; y < 2; ++y) std::memcpy(buf.data() + 1 + y * 20, row[y], sizeof row[y]);
  Image<std::uint16_t> un = FloatToU16(ImageView(buf.data() + 1, 2, 2, 1, PixelType::kF32, 20), "left");
  EXPECT_EQ(un.at(1, 0), 16384);
  EXPECT_EQ(un.at(0, 1), 49151);

  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity(), -0.01f, 1.0001f}) {
    Image<float> b = f;
    b.at(2, 1, 1) = bad;
    ExpectThrowWith<InvalidArgument>([&] { FloatToU16(b.view(), "right"); },
                                     {"right", "x=2", "y=1", "channel 1", "[0, 1]"});
  }
  // The vectorised rows against the definition, round(v * 65535) with
  // halves up, on rows of 4k + 3 samples (a scalar tail); bad samples in
  // both parts are found.
  Image<float> r(7, 5, 1);
  std::uint32_t state = 12345;
  for (std::size_t i = 0; i < r.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    r.data()[i] = static_cast<float>(state >> 8) / static_cast<float>(1u << 24);
  }
  r.at(0, 0) = 0.0f;
  r.at(1, 0) = 1.0f;
  r.at(2, 0) = 0.5f / 65535.0f;  // about a half: either neighbour, as the double product says
  Image<std::uint16_t> q = FloatToU16(r.view(), "left");
  for (std::size_t i = 0; i < r.size(); ++i)
    EXPECT_EQ(q.data()[i], static_cast<std::uint16_t>(static_cast<double>(r.data()[i]) * 65535.0 + 0.5)) << i;
  for (int x : {1, 6}) {  // in the four-sample part, in the tail
    Image<float> b = r;
    b.at(x, 3) = std::nanf("");
    ExpectThrowWith<InvalidArgument>([&] { FloatToU16(b.view(), "left"); }, {"x=" + std::to_string(x), "y=3", "nan"});
  }
  Image<float> bytes(3, 3, 1, 200.0f);
  ExpectThrowWith<InvalidArgument>([&] { FloatToU16(bytes.view(), "left"); }, {"200", "divide by 255"});
  Image<std::uint8_t> u8(3, 3, 1);
  EXPECT_THROW(FloatToU16(u8.view(), "left"), TypeMismatch);
  Image<float> two(3, 3, 2), empty;
  EXPECT_THROW(FloatToU16(two.view(), "left"), TypeMismatch);
  EXPECT_THROW(FloatToU16(empty.view(), "left"), InvalidArgument);
}

TEST(ImageView, CheckSameShape) {
  Image<std::uint8_t> a(4, 4, 3), b(4, 5, 3), c(4, 4, 1);
  Image<std::uint16_t> d(4, 4, 3);
  EXPECT_NO_THROW(CheckSameShape(a.view(), a.view(), "left", "right"));
  EXPECT_THROW(CheckSameShape(a.view(), b.view(), "left", "right"), InvalidArgument);
  EXPECT_THROW(CheckSameShape(a.view(), c.view(), "left", "right"), InvalidArgument);
  EXPECT_THROW(CheckSameShape(a.view(), d.view(), "left", "right"), InvalidArgument);
}

TEST(Image, ReleaseEmpties) {
  Image<float> img(2, 2, 1, 1.5f);
  Image<float>::Storage v = img.Release();
  EXPECT_EQ(v.size(), 4u);
  EXPECT_TRUE(img.empty());
}

}  // namespace
}  // namespace segstereo
