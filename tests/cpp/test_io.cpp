#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "segstereo/calib.hpp"
#include "segstereo/io.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

using testing::ReadBytes;
using testing::TempDir;
using testing::WriteBytes;

const float kInf = std::numeric_limits<float>::infinity();

using testing::ExpectThrowWith;

std::string FloatBytes(float v, bool little) {
  char b[4];
  std::memcpy(b, &v, 4);
  const std::uint16_t probe = 1;
  char first;
  std::memcpy(&first, &probe, 1);
  const bool host_little = first == 1;
  if (host_little != little) {
    std::swap(b[0], b[3]);
    std::swap(b[1], b[2]);
  }
  return std::string(b, 4);
}

// A PFM file built by hand: `rows_top_to_bottom` of w*c floats, written bottom row first.
std::string MakePfm(const std::string& header, const std::vector<std::vector<float>>& rows_top_to_bottom, bool little) {
  std::string s = header;
  for (auto it = rows_top_to_bottom.rbegin(); it != rows_top_to_bottom.rend(); ++it)
    for (float v : *it) s += FloatBytes(v, little);
  return s;
}

bool SameBits(float a, float b) { return std::memcmp(&a, &b, 4) == 0; }

Image<float> AwkwardFloats(int w, int h, int c) {
  Image<float> img(w, h, c);
  const float specials[] = {kInf, -0.0f, std::numeric_limits<float>::denorm_min(), 1e-30f, 3.5f, -2.25f,
                            std::numeric_limits<float>::max(), std::nanf("")};
  std::size_t i = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k, ++i) img.at(x, y, k) = (i % 3 == 0) ? specials[i % 8] : 0.37f * static_cast<float>(i) - 5.0f;
  return img;
}

void ExpectBitEqual(const Image<float>& a, const Image<float>& b) {
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  ASSERT_EQ(a.channels(), b.channels());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(SameBits(a.data()[i], b.data()[i])) << "sample " << i;
}

// ---------------------------------------------------------------------------
// PFM
// ---------------------------------------------------------------------------

TEST(Pfm, GreyRoundTripKeepsEveryBitOddSizes) {
  TempDir dir;
  for (auto [w, h] : {std::pair{1, 1}, {7, 5}, {1, 9}, {13, 1}}) {
    const Image<float> img = AwkwardFloats(w, h, 1);
    WritePfm(dir.file("a.pfm"), img.view());
    ExpectBitEqual(ReadPfm(dir.file("a.pfm")), img);
  }
}

TEST(Pfm, ColourRoundTrip) {
  TempDir dir;
  const Image<float> img = AwkwardFloats(5, 3, 3);
  WritePfm(dir.file("c.pfm"), img.view());
  const std::string bytes = ReadBytes(dir.file("c.pfm"));
  EXPECT_EQ(bytes.substr(0, 3), "PF\n");
  ExpectBitEqual(ReadPfm(dir.file("c.pfm")), img);
}

TEST(Pfm, WritesMiddleburyLayout) {
  // Header "Pf\n<w> <h>\n-1\n", little-endian floats, bottom row first.
  TempDir dir;
  Image<float> img(2, 2);
  img.at(0, 0) = 1.0f, img.at(1, 0) = 2.0f, img.at(0, 1) = 3.0f, img.at(1, 1) = kInf;
  WritePfm(dir.file("a.pfm"), img.view());
  const std::string expected = MakePfm("Pf\n2 2\n-1\n", {{1.0f, 2.0f}, {3.0f, kInf}}, true);
  EXPECT_EQ(ReadBytes(dir.file("a.pfm")), expected);
}

TEST(Pfm, ReadsBothByteOrdersBottomToTop) {
  TempDir dir;
  const std::vector<std::vector<float>> rows = {{1.5f, -2.0f, kInf}, {4.0f, 5.25f, 6.0f}};
  for (bool little : {true, false}) {
    WriteBytes(dir.file("a.pfm"), MakePfm(little ? "Pf\n3 2\n-1.0\n" : "Pf\n3 2\n1.0\n", rows, little));
    const Image<float> img = ReadPfm(dir.file("a.pfm"));
    ASSERT_EQ(img.width(), 3);
    ASSERT_EQ(img.height(), 2);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) EXPECT_TRUE(SameBits(img.at(x, y), rows[y][x])) << little << " " << x << "," << y;
  }
}

TEST(Pfm, ScaleMagnitudeIsIgnored) {
  TempDir dir;
  WriteBytes(dir.file("a.pfm"), MakePfm("Pf\n1 1\n-0.003922\n", {{42.0f}}, true));
  EXPECT_EQ(ReadPfm(dir.file("a.pfm")).at(0, 0), 42.0f);
}

TEST(Pfm, HeaderWhitespaceAndCommentVariations) {
  TempDir dir;
  const std::vector<std::vector<float>> rows = {{1.0f, 2.0f}, {3.0f, 4.0f}};
  for (const std::string header : {"Pf\r\n2 2\r\n-1\r\n", "Pf 2 2 -1\n", "Pf\n# made by hand\n2\t 2\n# scale\n-1\n",
                                   "Pf\n  2   2  \n-1.000000\n", "Pf\n2\n2\n-1 "}) {
    WriteBytes(dir.file("a.pfm"), MakePfm(header, rows, true));
    const Image<float> img = ReadPfm(dir.file("a.pfm"));
    ASSERT_EQ(img.width(), 2) << header;
    EXPECT_EQ(img.at(0, 0), 1.0f) << header;
    EXPECT_EQ(img.at(1, 1), 4.0f) << header;
  }
}

TEST(Pfm, NegativeStrideViewIsWrittenAsSeen) {
  TempDir dir;
  const Image<float> img = AwkwardFloats(4, 3, 1);
  const ImageView flipped(img.row(2), 4, 3, 1, PixelType::kF32, -img.stride_bytes());
  WritePfm(dir.file("f.pfm"), flipped);
  const Image<float> back = ReadPfm(dir.file("f.pfm"));
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_TRUE(SameBits(back.at(x, y), img.at(x, 2 - y)));
}

TEST(Pfm, MissingFileNamesThePath) {
  ExpectThrowWith<FileNotFound>([] { ReadPfm("/nonexistent/dir/x.pfm"); }, {"/nonexistent/dir/x.pfm"});
}

TEST(Pfm, MalformedHeadersNameFileAndProblem) {
  TempDir dir;
  const std::string f = dir.file("bad.pfm");
  const std::string data8 = FloatBytes(1.0f, true) + FloatBytes(2.0f, true);
  struct Case {
    std::string bytes;
    std::string needle;
  };
  const Case cases[] = {
      {"P5\n2 1\n-1\n" + data8, "bad magic"},
      {"pf\n2 1\n-1\n" + data8, "bad magic"},
      {"", "bad magic"},
      {"Pf\n0 1\n-1\n", "width is 0"},
      {"Pf\n2 0\n-1\n", "height is 0"},
      {"Pf\n-2 1\n-1\n" + data8, "negative"},
      {"Pf\n2 -1\n-1\n" + data8, "negative"},
      {"Pf\nabc 1\n-1\n" + data8, "not a whole number"},
      {"Pf\n2.5 1\n-1\n" + data8, "not a whole number"},
      {"Pf\n2 1\n0\n" + data8, "scale is 0"},
      {"Pf\n2 1\n0.0\n" + data8, "scale is 0"},
      {"Pf\n2 1\nabc\n" + data8, "not a finite number"},
      {"Pf\n2 1\nnan\n" + data8, "not a finite number"},
      {"Pf\n2 1\n", "header ends before the scale"},
      {"Pf\n2", "header ends before the height"},
      {"Pf\n2 1\n-1", "no pixel data"},
      {"Pf\n2 1\n-1\n" + data8.substr(0, 5), "truncated"},
      {"Pf\n2 2\n-1\n" + data8, "truncated"},
      {"Pf\n2 1\n-1\n" + data8 + "xxxx", "unexpected bytes"},
      // PFM has no comments after the scale: named as such, not as a wrong size.
      {"Pf\n2 1\n-1\n# made by hand\n" + data8, "comment or extra text after the scale line ('# made by hand'"},
      {"Pf\n2 1\n-1\nnote\r\n" + data8, "comment or extra text after the scale line ('note'"},
      {"Pf\n99999999999 1\n-1\n" + data8, "absurdly large"},
  };
  for (const Case& c : cases) {
    WriteBytes(f, c.bytes);
    ExpectThrowWith<FormatError>([&] { ReadPfm(f); }, {f, c.needle});
  }
}

TEST(Pfm, HugeHeaderDoesNotAllocate) {
  // 2e9 x 2e9 x 3 floats would be 48 EB: must be rejected from the file size, not by bad_alloc.
  TempDir dir;
  WriteBytes(dir.file("bomb.pfm"), "PF\n2000000000 2000000000\n-1\n" + std::string(64, '\0'));
  ExpectThrowWith<FormatError>([&] { ReadPfm(dir.file("bomb.pfm")); }, {"truncated", "bomb.pfm"});
}

TEST(Pfm, WriteRejectsWrongInput) {
  TempDir dir;
  Image<std::uint8_t> u8(2, 2);
  EXPECT_THROW(WritePfm(dir.file("a.pfm"), u8.view()), TypeMismatch);
  Image<float> two(2, 2, 2);
  EXPECT_THROW(WritePfm(dir.file("a.pfm"), two.view()), TypeMismatch);
  Image<float> empty;
  EXPECT_THROW(WritePfm(dir.file("a.pfm"), empty.view()), InvalidArgument);
  Image<float> ok(2, 2);
  ExpectThrowWith<IoError>([&] { WritePfm(dir.file("no/such/dir/a.pfm"), ok.view()); }, {"no/such/dir/a.pfm"});
}

TEST(Pfm, RealMiddleburyGroundTruth) {
  SEGSTEREO_REQUIRE_DATA(path, "middlebury2014_Q/Adirondack/disp0GT.pfm");
  SEGSTEREO_REQUIRE_DATA(calib_path, "middlebury2014_Q/Adirondack/calib.txt");
  const Image<float> gt = ReadPfm(path);
  const MiddleburyCalib calib = ReadMiddleburyCalib(calib_path);
  EXPECT_EQ(gt.width(), calib.width);
  EXPECT_EQ(gt.height(), calib.height);
  EXPECT_EQ(gt.channels(), 1);
  std::size_t inf = 0, finite = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const float v = gt.data()[i];
    if (v == kInf) {
      ++inf;
    } else {
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, static_cast<float>(calib.ndisp));
      ++finite;
    }
  }
  EXPECT_GT(inf, 0u);
  EXPECT_GT(finite, gt.size() / 2);
}

// ---------------------------------------------------------------------------
// KITTI disparity PNG
// ---------------------------------------------------------------------------

TEST(Kitti, RoundTripExactOnTheGridAndInfinity) {
  TempDir dir;
  DisparityImage d(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) d.at(x, y) = static_cast<float>(y * 5 + x) * 17.0f / 256.0f + 0.5f;
  d.at(2, 1) = kInf;
  d.at(4, 2) = 65535.0f / 256.0f;  // the largest representable value
  WriteKittiDisparity(dir.file("d.png"), d.view());
  const DisparityImage back = ReadKittiDisparity(dir.file("d.png"));
  EXPECT_TRUE(back == d);
}

TEST(Kitti, StoresValueTimes256AndZeroForInvalid) {
  TempDir dir;
  DisparityImage d(3, 1);
  d.at(0, 0) = 1.5f, d.at(1, 0) = kInf, d.at(2, 0) = 10.0f + 1.0f / 1024.0f;  // rounds to 2560
  WriteKittiDisparity(dir.file("d.png"), d.view());
  const LoadedImage raw = ReadImage(dir.file("d.png"));
  ASSERT_EQ(raw.type, PixelType::kU16);
  ASSERT_EQ(raw.channels(), 1);
  EXPECT_EQ(raw.u16.at(0, 0), 384);
  EXPECT_EQ(raw.u16.at(1, 0), 0);
  EXPECT_EQ(raw.u16.at(2, 0), 2560);
}

TEST(Kitti, RoundsToNearestSixteenth) {
  TempDir dir;
  DisparityImage d(4, 1);
  d.at(0, 0) = 3.0f + 0.4f / 256.0f;   // -> 768
  d.at(1, 0) = 3.0f + 0.6f / 256.0f;   // -> 769
  d.at(2, 0) = 100.123f;
  d.at(3, 0) = 255.99f;                // -> 65533
  WriteKittiDisparity(dir.file("d.png"), d.view());
  const DisparityImage back = ReadKittiDisparity(dir.file("d.png"));
  EXPECT_EQ(back.at(0, 0), 768.0f / 256.0f);
  EXPECT_EQ(back.at(1, 0), 769.0f / 256.0f);
  EXPECT_LE(std::abs(back.at(2, 0) - 100.123f), 0.5f / 256.0f + 1e-6f);
  EXPECT_EQ(back.at(3, 0), 65533.0f / 256.0f);
}

TEST(Kitti, TinyFiniteValueStaysValid) {
  // 0 and values below 1/512 would round to the invalid code 0: written as 1.
  TempDir dir;
  DisparityImage d(3, 1);
  d.at(0, 0) = 0.0f, d.at(1, 0) = 0.001f, d.at(2, 0) = 1.9f / 512.0f;
  WriteKittiDisparity(dir.file("d.png"), d.view());
  const DisparityImage back = ReadKittiDisparity(dir.file("d.png"));
  EXPECT_EQ(back.at(0, 0), 1.0f / 256.0f);
  EXPECT_EQ(back.at(1, 0), 1.0f / 256.0f);
  EXPECT_EQ(back.at(2, 0), 1.0f / 256.0f);  // 1.9/512*256 = 0.95 -> 1 by rounding
}

TEST(Kitti, WriteRejectsValuesItCannotHold) {
  TempDir dir;
  const std::string f = dir.file("d.png");
  struct Case {
    float value;
    std::string needle;
  };
  const Case cases[] = {{-0.5f, "negative"}, {-kInf, "negative"}, {std::nanf(""), "NaN"},
                        {256.0f, "too large"}, {255.999f, "too large"}, {1e30f, "too large"}};
  for (const Case& c : cases) {
    DisparityImage d(3, 2, 1, 1.0f);
    d.at(2, 1) = c.value;
    ExpectThrowWith<InvalidArgument>([&] { WriteKittiDisparity(f, d.view()); }, {c.needle, "x=2, y=1", f});
  }
  DisparityImage ok(2, 2, 1, 1.0f);
  EXPECT_THROW(WriteKittiDisparity(dir.file("d.pfm"), ok.view()), InvalidArgument);
  Image<std::uint16_t> u16(2, 2);
  EXPECT_THROW(WriteKittiDisparity(f, u16.view()), TypeMismatch);
}

TEST(Kitti, ReadRejectsEightBitAndMissing) {
  TempDir dir;
  Image<std::uint8_t> grey(3, 2, 1, 7);
  WriteImage(dir.file("g.png"), grey.view());
  ExpectThrowWith<FormatError>([&] { ReadKittiDisparity(dir.file("g.png")); }, {"16-bit", "g.png"});
  EXPECT_THROW(ReadKittiDisparity(dir.file("missing.png")), FileNotFound);
}

TEST(Kitti, RealGroundTruth) {
  SEGSTEREO_REQUIRE_DATA(path, "kitti2012/000027_10/disp_noc.png");
  const DisparityImage d = ReadKittiDisparity(path);
  EXPECT_EQ(d.width(), 1241);
  EXPECT_EQ(d.height(), 376);
  std::size_t finite = 0, inf = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float v = d.data()[i];
    if (v == kInf) ++inf;
    else {
      ASSERT_GT(v, 0.0f);
      ASSERT_LT(v, 256.0f);
      ++finite;
    }
  }
  EXPECT_GT(finite, d.size() / 10);  // sparse LiDAR ground truth
  EXPECT_GT(inf, d.size() / 10);
}

// ---------------------------------------------------------------------------
// Images through OpenCV
// ---------------------------------------------------------------------------

TEST(Images, ReadsRgbOrderFromAHandMadePpm) {
  // Our own PPM bytes (R, G, B per pixel) so the check does not rely on OpenCV's writer.
  TempDir dir;
  WriteBytes(dir.file("a.ppm"), std::string("P6\n2 1\n255\n") + std::string("\x0a\x14\x1e\x28\x32\x3c", 6));
  const LoadedImage img = ReadImage(dir.file("a.ppm"));
  ASSERT_EQ(img.type, PixelType::kU8);
  ASSERT_EQ(img.channels(), 3);
  EXPECT_EQ(img.u8.at(0, 0, 0), 10);
  EXPECT_EQ(img.u8.at(0, 0, 1), 20);
  EXPECT_EQ(img.u8.at(0, 0, 2), 30);
  EXPECT_EQ(img.u8.at(1, 0, 0), 40);
  EXPECT_EQ(img.u8.at(1, 0, 2), 60);
}

TEST(Images, WritesRgbOrderToPpm) {
  TempDir dir;
  Image<std::uint8_t> img(1, 1, 3);
  img.at(0, 0, 0) = 1, img.at(0, 0, 1) = 2, img.at(0, 0, 2) = 3;
  WriteImage(dir.file("a.ppm"), img.view());
  const std::string bytes = ReadBytes(dir.file("a.ppm"));
  ASSERT_GE(bytes.size(), 3u);
  EXPECT_EQ(bytes.substr(bytes.size() - 3), std::string("\x01\x02\x03", 3));
}

template <class T>
Image<T> Pattern(int w, int h, int c, int mul) {
  Image<T> img(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) img.at(x, y, k) = static_cast<T>((x * 7 + y * 13 + k * 29) * mul % 65536);
  return img;
}

TEST(Images, RoundTripsEveryFormatDepthAndChannelCount) {
  TempDir dir;
  for (const char* ext : {".png", ".ppm", ".pgm"}) {
    for (int c : {1, 3}) {
      if ((std::string(ext) == ".ppm" && c != 3) || (std::string(ext) == ".pgm" && c != 1)) continue;
      const std::string f = dir.file(std::string("a") + ext);
      const Image<std::uint8_t> a8 = Pattern<std::uint8_t>(5, 3, c, 1);
      WriteImage(f, a8.view());
      const LoadedImage r8 = ReadImage(f);
      ASSERT_EQ(r8.type, PixelType::kU8) << ext;
      EXPECT_TRUE(r8.u8 == a8) << ext << " c=" << c;
      const Image<std::uint16_t> a16 = Pattern<std::uint16_t>(5, 3, c, 257);
      WriteImage(f, a16.view());
      const LoadedImage r16 = ReadImage(f);
      ASSERT_EQ(r16.type, PixelType::kU16) << ext;
      EXPECT_TRUE(r16.u16 == a16) << ext << " c=" << c;
    }
  }
}

TEST(Images, AlphaIsDroppedAndModesConvert) {
  TempDir dir;
  const Image<std::uint8_t> rgba = Pattern<std::uint8_t>(4, 2, 4, 1);
  WriteImage(dir.file("a.png"), rgba.view());
  const LoadedImage rgb = ReadImage(dir.file("a.png"));
  ASSERT_EQ(rgb.channels(), 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(rgb.u8.at(x, y, k), rgba.at(x, y, k));
  const LoadedImage grey = ReadImage(dir.file("a.png"), ReadMode::kGrey);
  EXPECT_EQ(grey.channels(), 1);
  // Pure colours convert with the usual luminance weights: R 255 -> 76 (0.299 * 255).
  Image<std::uint8_t> red(1, 1, 3);
  red.at(0, 0, 0) = 255;
  WriteImage(dir.file("r.png"), red.view());
  EXPECT_NEAR(ReadImage(dir.file("r.png"), ReadMode::kGrey).u8.at(0, 0), 76, 1);

  const Image<std::uint16_t> g16 = Pattern<std::uint16_t>(3, 3, 1, 300);
  WriteImage(dir.file("g.png"), g16.view());
  const LoadedImage colour = ReadImage(dir.file("g.png"), ReadMode::kColour);
  ASSERT_EQ(colour.type, PixelType::kU16);
  ASSERT_EQ(colour.channels(), 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(colour.u16.at(2, 1, k), g16.at(2, 1));
}

TEST(Images, ViewWithPaddedAndNegativeStrideIsWrittenAsSeen) {
  TempDir dir;
  const Image<std::uint8_t> big = Pattern<std::uint8_t>(6, 4, 3, 1);
  // Columns 1..3 of every row: a padded stride.
  const ImageView sub(big.row(0) + 3, 3, 4, 3, PixelType::kU8, big.stride_bytes());
  WriteImage(dir.file("s.png"), sub);
  const LoadedImage s = ReadImage(dir.file("s.png"));
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 3; ++x) EXPECT_EQ(s.u8.at(x, y, 2), big.at(x + 1, y, 2));
  const ImageView flipped(big.row(3), 6, 4, 3, PixelType::kU8, -big.stride_bytes());
  WriteImage(dir.file("f.png"), flipped);
  const LoadedImage f = ReadImage(dir.file("f.png"));
  for (int y = 0; y < 4; ++y) EXPECT_EQ(f.u8.at(5, y, 1), big.at(5, 3 - y, 1));
}

TEST(Images, ErrorsNameTheProblem) {
  TempDir dir;
  const Image<std::uint8_t> grey(2, 2), rgb(2, 2, 3), two(2, 2, 2);
  ExpectThrowWith<InvalidArgument>([&] { WriteImage(dir.file("a.jpg"), rgb.view()); }, {".jpg", ".png"});
  ExpectThrowWith<TypeMismatch>([&] { WriteImage(dir.file("a.ppm"), grey.view()); }, {"PPM"});
  ExpectThrowWith<TypeMismatch>([&] { WriteImage(dir.file("a.pgm"), rgb.view()); }, {"PGM"});
  ExpectThrowWith<TypeMismatch>([&] { WriteImage(dir.file("a.png"), two.view()); }, {"2 channels"});
  const Image<float> f(2, 2);
  ExpectThrowWith<TypeMismatch>([&] { WriteImage(dir.file("a.png"), f.view()); }, {"float32"});
  const Image<std::uint8_t> empty;
  EXPECT_THROW(WriteImage(dir.file("a.png"), empty.view()), InvalidArgument);
  ExpectThrowWith<IoError>([&] { WriteImage(dir.file("no/dir/a.png"), rgb.view()); }, {"no/dir/a.png"});
  ExpectThrowWith<FileNotFound>([&] { ReadImage(dir.file("missing.png")); }, {"missing.png"});
  WriteBytes(dir.file("junk.png"), "this is not a png");
  ExpectThrowWith<FormatError>([&] { ReadImage(dir.file("junk.png")); }, {"junk.png", "decode"});
  ExpectThrowWith<IoError>([&] { ReadImage(dir.path().string()); }, {"directory"});
  ExpectThrowWith<InvalidArgument>([] { ParseReadMode("rgb"); }, {"'rgb'", "unchanged", "grey", "colour"});
  EXPECT_EQ(ParseReadMode("gray"), ReadMode::kGrey);
  EXPECT_EQ(ParseReadMode("color"), ReadMode::kColour);
}

TEST(Images, PaletteMaskReadsAsGreyLevelsNotIndices) {
  // Middlebury 2003 masks are palette PNGs (index 0 = black, 1 = white).
  SEGSTEREO_REQUIRE_DATA(path, "middlebury2003_quarter/cones/nonocc.png");
  const LoadedImage m = ReadImage(path, ReadMode::kGrey);
  ASSERT_EQ(m.type, PixelType::kU8);
  ASSERT_EQ(m.channels(), 1);
  std::size_t white = 0;
  for (std::size_t i = 0; i < m.u8.size(); ++i) {
    const std::uint8_t v = m.u8.data()[i];
    ASSERT_TRUE(v == 0 || v == 255) << "value " << int(v) << " (a palette index would be 0 or 1)";
    white += v == 255;
  }
  EXPECT_GT(white, m.u8.size() / 2);
  EXPECT_LT(white, m.u8.size());
}

TEST(Images, RealMiddleburyImage) {
  SEGSTEREO_REQUIRE_DATA(path, "middlebury2014_Q/Adirondack/im0.png");
  const LoadedImage img = ReadImage(path);
  EXPECT_EQ(img.type, PixelType::kU8);
  EXPECT_EQ(img.width(), 718);
  EXPECT_EQ(img.height(), 496);
  EXPECT_EQ(img.channels(), 3);
}

// ---------------------------------------------------------------------------
// Writers replace a file whole or not at all.
// ---------------------------------------------------------------------------

// Each writer, over an existing file of other contents.
struct Writer {
  const char* name;
  const char* file;
  std::function<void(const std::string&)> write;
};

std::vector<Writer> Writers() {
  // Noise, so that every file is well above the 4096-byte limit below even compressed.
  static const Image<float> disp = AwkwardFloats(64, 48, 1);
  static const Image<std::uint8_t> rgb = [] {
    Image<std::uint8_t> img(64, 48, 3);
    std::mt19937 rng(3);
    for (std::size_t i = 0; i < img.size(); ++i) img.data()[i] = static_cast<std::uint8_t>(rng());
    return img;
  }();
  static const Image<float> kitti = [] {
    Image<float> d(64, 48);
    std::mt19937 rng(4);
    for (std::size_t i = 0; i < d.size(); ++i) d.data()[i] = static_cast<float>(rng() % 60000) / 256.0f;
    return d;
  }();
  return {
      {"WritePfm", "a.pfm", [](const std::string& f) { WritePfm(f, disp.view()); }},
      {"WriteImage", "a.png", [](const std::string& f) { WriteImage(f, rgb.view()); }},
      {"WriteImage", "a.ppm", [](const std::string& f) { WriteImage(f, rgb.view()); }},
      {"WriteKittiDisparity", "k.png", [](const std::string& f) { WriteKittiDisparity(f, kitti.view()); }},
      {"WriteMiddleburyCalib", "calib.txt",
       [](const std::string& f) {
         MiddleburyCalib c;
         c.width = 64, c.height = 48, c.ndisp = 16, c.baseline = 100;
         c.extra.emplace_back("note", std::string(6000, 'x'));  // larger than the limit below
         WriteMiddleburyCalib(f, c);
       }},
  };
}

TEST(Writers, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  // A file size limit makes writing fail part way, as a full disk does.
  for (const Writer& w : Writers()) {
    TempDir dir;
    const std::string f = dir.file(w.file);
    const std::string old_bytes = "old contents that must survive";
    WriteBytes(f, old_bytes);
    {
      testing::FileSizeLimit limit(4096);
      ExpectThrowWith<IoError>([&] { w.write(f); }, {w.name, f});
    }
    EXPECT_EQ(ReadBytes(f), old_bytes) << w.name << " " << w.file;
    EXPECT_EQ(testing::DirectoryEntries(dir.path()), std::vector<std::string>{w.file}) << w.name;
    // Without the limit the same call replaces the file.
    w.write(f);
    EXPECT_NE(ReadBytes(f), old_bytes) << w.name;
    EXPECT_EQ(testing::DirectoryEntries(dir.path()), std::vector<std::string>{w.file}) << w.name;
  }
}

TEST(Writers, ErrorsNameThePathAndTheReason) {
  for (const Writer& w : Writers()) {
    TempDir dir;
    // The directory does not exist.
    const std::string missing = dir.file("no/such/dir/") + w.file;
    ExpectThrowWith<IoError>([&] { w.write(missing); }, {w.name, missing, "does not exist"});
    // A part of the path is a regular file (root cannot write there either).
    WriteBytes(dir.file("plain"), "a file");
    const std::string under_file = dir.file("plain/") + w.file;
    ExpectThrowWith<IoError>([&] { w.write(under_file); }, {w.name, under_file, "not a directory"});
    // The target is a directory: it stays as it was.
    const std::string as_dir = dir.file(w.file);
    std::filesystem::create_directory(as_dir);
    WriteBytes(as_dir + "/inside", "kept");
    ExpectThrowWith<IoError>([&] { w.write(as_dir); }, {w.name, as_dir, "directory"});
    EXPECT_EQ(ReadBytes(as_dir + "/inside"), "kept");
    EXPECT_EQ(testing::DirectoryEntries(dir.path()), (std::vector<std::string>{w.file, "plain"})) << w.name;
  }
}

TEST(Writers, KeepThePermissionsAndWriteThroughSymbolicLinks) {
  TempDir dir;
  const Image<float> img = AwkwardFloats(3, 2, 1);
  const std::string f = dir.file("a.pfm"), link = dir.file("link.pfm");
  WriteBytes(f, "old");
  std::filesystem::permissions(f, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                                      std::filesystem::perms::group_read);
  std::filesystem::create_symlink("a.pfm", link);
  WritePfm(link, img.view());
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  ExpectBitEqual(ReadPfm(f), img);
  EXPECT_EQ(std::filesystem::status(f).permissions(), std::filesystem::perms::owner_read |
                                                           std::filesystem::perms::owner_write |
                                                           std::filesystem::perms::group_read);
  EXPECT_EQ(testing::DirectoryEntries(dir.path()), (std::vector<std::string>{"a.pfm", "link.pfm"}));
  // A link to a file not there yet: the file is made, the link stays.
  std::filesystem::create_symlink("new.pfm", dir.file("dangling.pfm"));
  WritePfm(dir.file("dangling.pfm"), img.view());
  EXPECT_TRUE(std::filesystem::is_symlink(dir.file("dangling.pfm")));
  ExpectBitEqual(ReadPfm(dir.file("new.pfm")), img);
}

}  // namespace
}  // namespace segstereo
