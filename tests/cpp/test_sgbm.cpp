#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "segstereo/evaluate.hpp"
#include "segstereo/io.hpp"
#include "segstereo/sgbm.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

using testing::ExpectThrowWith;

const float kInf = std::numeric_limits<float>::infinity();

// A random-texture pair with constant disparity `shift`: right(x) = left(x + shift).
struct Pair {
  Image<std::uint8_t> left, right;
};

Pair ShiftedPair(int w, int h, int c, int shift, unsigned seed = 1) {
  std::mt19937 rng(seed);
  // Blocky texture (2x2 cells) so that matching is unambiguous but not trivial.
  Image<std::uint8_t> wide(w + shift, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w + shift; ++x)
      for (int k = 0; k < c; ++k)
        wide.at(x, y, k) = (x % 2 == 0 && y % 2 == 0) ? static_cast<std::uint8_t>(rng() % 256)
                                                      : wide.at(x - x % 2, y - y % 2, k);
  Pair p{Image<std::uint8_t>(w, h, c), Image<std::uint8_t>(w, h, c)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) {
        p.left.at(x, y, k) = wide.at(x, y, k);
        p.right.at(x, y, k) = wide.at(x + shift, y, k);
      }
  return p;
}

double FractionNear(const DisparityImage& d, float value, int x0) {
  std::size_t good = 0, total = 0;
  for (int y = 0; y < d.height(); ++y)
    for (int x = x0; x < d.width(); ++x, ++total) good += std::abs(d.at(x, y) - value) <= 0.5f;
  return static_cast<double>(good) / static_cast<double>(total);
}

TEST(SgbmOptions, NumDisparitiesRoundsUpToSixteen) {
  SgbmOptions o;
  for (auto [n, expected] : {std::pair{1, 16}, {15, 16}, {16, 16}, {17, 32}, {73, 80}, {128, 128}, {145, 160}}) {
    o.ndisp = n;
    EXPECT_EQ(o.NumDisparities(), expected) << n;
  }
}

TEST(SgbmOptions, CheckNamesTheField) {
  auto expect_bad = [](auto modify, const char* field) {
    SgbmOptions o;
    modify(o);
    try {
      o.Check();
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(SgbmOptions().Check());
  expect_bad([](SgbmOptions& o) { o.ndisp = 0; }, "ndisp");
  expect_bad([](SgbmOptions& o) { o.ndisp = -16; }, "ndisp");
  expect_bad([](SgbmOptions& o) { o.block_size = 4; }, "block_size");
  expect_bad([](SgbmOptions& o) { o.block_size = 0; }, "block_size");
  expect_bad([](SgbmOptions& o) { o.p1 = -1; }, "p1");
  expect_bad([](SgbmOptions& o) { o.p2 = -1; }, "p2");
  expect_bad([](SgbmOptions& o) { o.p1 = 100, o.p2 = 50; }, "p2");
  expect_bad([](SgbmOptions& o) { o.uniqueness_ratio = 101; }, "uniqueness_ratio");
  expect_bad([](SgbmOptions& o) { o.speckle_window_size = -1; }, "speckle_window_size");
  expect_bad([](SgbmOptions& o) { o.speckle_range = -1; }, "speckle_range");
  expect_bad([](SgbmOptions& o) { o.pre_filter_cap = 0; }, "pre_filter_cap");
  expect_bad([](SgbmOptions& o) { o.pre_filter_cap = 64; }, "pre_filter_cap");
  expect_bad([](SgbmOptions& o) { o.min_disparity = 2040; }, "min_disparity");
  expect_bad([](SgbmOptions& o) { o.min_disparity = -3000; }, "min_disparity");
}

TEST(Sgbm, RecoversAConstantShift) {
  const Pair p = ShiftedPair(120, 40, 3, 7);
  SgbmOptions o;
  o.ndisp = 16;
  const DisparityImage d = RunSgbm(p.left.view(), p.right.view(), o);
  ASSERT_EQ(d.width(), 120);
  ASSERT_EQ(d.height(), 40);
  EXPECT_GT(FractionNear(d, 7.0f, 16), 0.9);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float v = d.data()[i];
    ASSERT_TRUE(v == kInf || (v >= 0.0f && v <= 15.0f)) << v;  // +inf or inside the searched range
  }
}

TEST(Sgbm, LeftBorderIsInvalidWithoutPaddingAndMatchedWithIt) {
  const Pair p = ShiftedPair(120, 40, 1, 5);
  SgbmOptions o;
  o.ndisp = 30;  // -> 32
  o.pad_left = false;
  const DisparityImage plain = RunSgbm(p.left.view(), p.right.view(), o);
  // OpenCV never matches the first min_disparity + numDisparities - 1 columns.
  for (int y = 0; y < plain.height(); ++y)
    for (int x = 0; x < 31; ++x) ASSERT_EQ(plain.at(x, y), kInf) << x << "," << y;
  o.pad_left = true;
  const DisparityImage padded = RunSgbm(p.left.view(), p.right.view(), o);
  // Pixels x >= 5 have their match inside the right image: most are recovered.
  std::size_t good = 0, total = 0;
  for (int y = 0; y < padded.height(); ++y)
    for (int x = 8; x < 31; ++x, ++total) good += std::abs(padded.at(x, y) - 5.0f) <= 0.5f;
  EXPECT_GT(static_cast<double>(good) / static_cast<double>(total), 0.8);
  EXPECT_GT(FractionNear(padded, 5.0f, 32), 0.9);
}

TEST(Sgbm, MinDisparityShiftsTheRange) {
  const Pair p = ShiftedPair(120, 32, 1, 20);
  SgbmOptions o;
  o.ndisp = 16;
  o.min_disparity = 12;  // searches 12..27
  const DisparityImage d = RunSgbm(p.left.view(), p.right.view(), o);
  EXPECT_GT(FractionNear(d, 20.0f, 28), 0.9);
  for (std::size_t i = 0; i < d.size(); ++i) ASSERT_TRUE(d.data()[i] == kInf || d.data()[i] >= 12.0f);
}

TEST(Sgbm, Uint16MatchesUint8WhenItIsTheSameData) {
  const Pair p = ShiftedPair(64, 24, 3, 4);
  Image<std::uint16_t> l16(64, 24, 3), r16(64, 24, 3);
  for (std::size_t i = 0; i < l16.size(); ++i) {
    l16.data()[i] = static_cast<std::uint16_t>(p.left.data()[i] * 257);
    r16.data()[i] = static_cast<std::uint16_t>(p.right.data()[i] * 257);
  }
  // Make sure the full range is used so the 255/max factor is exactly 1/257.
  l16.at(0, 0, 0) = 65535;
  Image<std::uint8_t> l8 = p.left;
  l8.at(0, 0, 0) = 255;
  SgbmOptions o;
  o.ndisp = 16;
  EXPECT_TRUE(RunSgbm(l16.view(), r16.view(), o) == RunSgbm(l8.view(), p.right.view(), o));
}

TEST(Sgbm, AlphaIsIgnoredAndStridesDoNotMatter) {
  const Pair p = ShiftedPair(64, 24, 3, 4);
  Image<std::uint8_t> l4(64, 24, 4, 200), r4(64, 24, 4, 17);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 64; ++x)
      for (int k = 0; k < 3; ++k) l4.at(x, y, k) = p.left.at(x, y, k), r4.at(x, y, k) = p.right.at(x, y, k);
  SgbmOptions o;
  o.ndisp = 16;
  const DisparityImage ref = RunSgbm(p.left.view(), p.right.view(), o);
  EXPECT_TRUE(RunSgbm(l4.view(), r4.view(), o) == ref);
  // The same pixels inside wider rows (padded stride).
  Image<std::uint8_t> wl(80, 24, 3), wr(80, 24, 3);
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 64; ++x)
      for (int k = 0; k < 3; ++k) wl.at(x + 5, y, k) = p.left.at(x, y, k), wr.at(x + 5, y, k) = p.right.at(x, y, k);
  const ImageView vl(wl.row(0) + 15, 64, 24, 3, PixelType::kU8, wl.stride_bytes());
  const ImageView vr(wr.row(0) + 15, 64, 24, 3, PixelType::kU8, wr.stride_bytes());
  EXPECT_TRUE(RunSgbm(vl, vr, o) == ref);
  // Deterministic.
  EXPECT_TRUE(RunSgbm(p.left.view(), p.right.view(), o) == ref);
}

TEST(Sgbm, RestoresTheOpenCvThreadCount) {
  const Pair p = ShiftedPair(48, 16, 1, 3);
  const int before = cv::getNumThreads();
  cv::setNumThreads(2);
  SgbmOptions o;
  o.ndisp = 16;
  RunSgbm(p.left.view(), p.right.view(), o);
  EXPECT_EQ(cv::getNumThreads(), 2);
  cv::setNumThreads(before);
}

TEST(Sgbm, ConcurrentCallsAgreeAndRestoreTheThreadCount) {
  const Pair p = ShiftedPair(64, 24, 3, 4);
  SgbmOptions o;
  o.ndisp = 16;
  const DisparityImage ref = RunSgbm(p.left.view(), p.right.view(), o);
  const int before = cv::getNumThreads();
  cv::setNumThreads(2);
  std::vector<int> same(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 5; ++i) same[t] += RunSgbm(p.left.view(), p.right.view(), o) == ref;
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(cv::getNumThreads(), 2);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(same[t], 5) << t;
  cv::setNumThreads(before);
}

TEST(Sgbm, TinyImagesGiveInvalidNotCrashes) {
  for (auto [w, h] : {std::pair{1, 1}, {1, 7}, {7, 1}, {3, 3}}) {
    const Image<std::uint8_t> img(w, h, 1, 100);
    const DisparityImage d = RunSgbm(img.view(), img.view(), SgbmOptions());
    EXPECT_EQ(d.width(), w);
    EXPECT_EQ(d.height(), h);
  }
}

TEST(Sgbm, BadInputs) {
  const Image<std::uint8_t> a(32, 16, 3), b(32, 17, 3), grey(32, 16, 1);
  EXPECT_THROW(RunSgbm(a.view(), b.view(), SgbmOptions()), InvalidArgument);
  EXPECT_THROW(RunSgbm(a.view(), grey.view(), SgbmOptions()), InvalidArgument);
  const Image<float> f(32, 16);
  EXPECT_THROW(RunSgbm(f.view(), f.view(), SgbmOptions()), TypeMismatch);
  const Image<std::uint8_t> empty;
  EXPECT_THROW(RunSgbm(empty.view(), empty.view(), SgbmOptions()), InvalidArgument);
  SgbmOptions o;
  o.block_size = 2;
  EXPECT_THROW(RunSgbm(a.view(), a.view(), o), InvalidArgument);
  // p1 given, p2 derived (32 * 3 * 5^2 = 2400): p2 must exceed p1.
  o = SgbmOptions();
  o.p1 = 5000;
  EXPECT_THROW(RunSgbm(a.view(), a.view(), o), InvalidArgument);
}

// The plain OpenCV call (benchmarks) is RunSgbm without its conversions:
// the same disparities, in OpenCV's fixed point, in the caller's buffer.
TEST(OpenCvSgbm, EqualsTheWrapperWithoutPaddingInFixedPoint) {
  for (int c : {1, 3}) {
    const Pair p = ShiftedPair(96, 24, c, 6, static_cast<unsigned>(c));
    SgbmOptions o;
    o.ndisp = 16;
    o.min_disparity = 2;
    o.pad_left = false;
    const DisparityImage ref = RunSgbm(p.left.view(), p.right.view(), o);
    // Rows wider than the image (stride 2 * 100 bytes), guard values around them.
    const int stride = 100;
    std::vector<std::int16_t> out(static_cast<std::size_t>(stride) * 24, std::int16_t{12345});
    RunOpenCvSgbm(p.left.view(), p.right.view(), o, out.data(), stride * 2);
    int valid = 0;
    for (int y = 0; y < 24; ++y) {
      for (int x = 0; x < 96; ++x) {
        const std::int16_t v = out[static_cast<std::size_t>(y * stride + x)];
        if (ref.at(x, y) == kInf) {
          ASSERT_LT(v, o.min_disparity * 16) << x << "," << y;
        } else {
          ASSERT_EQ(static_cast<float>(v) / 16.0f, ref.at(x, y)) << x << "," << y;
          ++valid;
        }
      }
      for (int x = 96; x < stride; ++x) ASSERT_EQ(out[static_cast<std::size_t>(y * stride + x)], 12345);
    }
    EXPECT_GT(valid, 96 * 24 / 2) << c;  // not all invalid: the comparison compared something
  }
}

TEST(OpenCvSgbm, RefusesWhatItWouldHaveToConvert) {
  const Pair p = ShiftedPair(32, 16, 3, 2);
  std::vector<std::int16_t> out(32 * 16);
  SgbmOptions o;
  o.ndisp = 16;
  // pad_left is RunSgbm's (true by default): this call does not pad.
  ExpectThrowWith<InvalidArgument>([&] { RunOpenCvSgbm(p.left.view(), p.right.view(), o, out.data(), 64); },
                                   {"pad_left"});
  o.pad_left = false;
  const Image<std::uint16_t> w16(32, 16, 3);
  ExpectThrowWith<TypeMismatch>([&] { RunOpenCvSgbm(w16.view(), w16.view(), o, out.data(), 64); }, {"uint8"});
  const Image<std::uint8_t> four(32, 16, 4);
  ExpectThrowWith<TypeMismatch>([&] { RunOpenCvSgbm(four.view(), four.view(), o, out.data(), 64); }, {"1 or 3"});
  const Image<std::uint8_t> other(32, 17, 3);
  EXPECT_THROW(RunOpenCvSgbm(p.left.view(), other.view(), o, out.data(), 64), InvalidArgument);
  ExpectThrowWith<InvalidArgument>([&] { RunOpenCvSgbm(p.left.view(), p.right.view(), o, out.data(), 62); },
                                   {"out_stride"});
  ExpectThrowWith<InvalidArgument>([&] { RunOpenCvSgbm(p.left.view(), p.right.view(), o, nullptr, 64); }, {"null"});
  ImageView flipped = p.left.view();
  flipped.data = p.left.view().row<std::uint8_t>(15);
  flipped.stride = -flipped.stride;
  ExpectThrowWith<InvalidArgument>([&] { RunOpenCvSgbm(flipped, flipped, o, out.data(), 64); }, {"positive strides"});
}

TEST(Sgbm, PlausibleOnAdirondackQ) {
  SEGSTEREO_REQUIRE_DATA(l, "middlebury2014_Q/Adirondack/im0.png");
  SEGSTEREO_REQUIRE_DATA(r, "middlebury2014_Q/Adirondack/im1.png");
  SEGSTEREO_REQUIRE_DATA(g, "middlebury2014_Q/Adirondack/disp0GT.pfm");
  SEGSTEREO_REQUIRE_DATA(m, "middlebury2014_Q/Adirondack/mask0nocc.png");
  const LoadedImage left = ReadImage(l), right = ReadImage(r), mask = ReadImage(m, ReadMode::kGrey);
  SgbmOptions o;
  o.ndisp = 73;  // calib.txt
  const DisparityImage d = RunSgbm(left.view(), right.view(), o);
  const EvalResult e = Evaluate(d.view(), ReadPfm(g).view(), mask.view());
  EXPECT_LT(e.bad2_0, 30.0);
  EXPECT_GT(e.invalid, 0.0);  // some pixels fail the checks
  EXPECT_LT(e.invalid, 20.0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float v = d.data()[i];
    ASSERT_TRUE(v == kInf || (v >= 0.0f && v < 80.0f)) << v;
  }
}

}  // namespace
}  // namespace segstereo
