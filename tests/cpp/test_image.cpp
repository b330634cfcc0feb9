#include <gtest/gtest.h>

#include "segstereo/image.hpp"

namespace segstereo {
namespace {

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
