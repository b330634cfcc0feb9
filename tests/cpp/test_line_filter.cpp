#include <gtest/gtest.h>

#include <random>

#include "segmenter_test_util.hpp"
#include "segstereo/line_filter.hpp"
#include "segstereo/segmenter_reference.hpp"

namespace segstereo {
namespace {

using test::Layout;
using test::MakeImage;

// Streams every row of `view` through a LineFilter and collects the work image.
Image<std::uint16_t> RunFilter(const ImageView& view, bool colour, int smoothing, std::vector<int>* produced_at) {
  LineFilter f(view.width, view.channels, view.type, colour, smoothing);
  Image<std::uint16_t> out(view.width, view.height, f.channels());
  int expected_row = 0;
  const auto take = [&](int pushed) {
    EXPECT_EQ(f.row_index(), expected_row);
    for (int c = 0; c < f.channels(); ++c)
      for (int x = 0; x < view.width; ++x) out.at(x, f.row_index(), c) = f.Row()[x * f.channels() + c];
    if (produced_at) produced_at->push_back(pushed);
    ++expected_row;
  };
  for (int y = 0; y < view.height; ++y) {
    const bool ready = view.type == PixelType::kU8 ? f.Push(view.row<std::uint8_t>(y)) : f.Push(view.row<std::uint16_t>(y));
    if (ready) take(y + 1);
  }
  while (f.Flush()) take(-1);
  EXPECT_EQ(expected_row, view.height);
  return out;
}

TEST(LineFilter, MatchesReferenceOnAwkwardSizes) {
  std::mt19937 rng(1);
  // Widths 16, 32, 47 and 64 also exercise the 16-pixel SIMD grey of 8-bit
  // RGB (whole blocks, blocks and a tail).
  const int sizes[][2] = {{1, 1}, {1, 7}, {7, 1}, {2, 2}, {5, 3}, {13, 9}, {31, 4}, {3, 17},
                          {16, 3}, {32, 2}, {47, 3}, {64, 2}};
  for (const auto& sz : sizes)
    for (const PixelType type : {PixelType::kU8, PixelType::kU16})
      for (const int channels : {1, 3, 4})
        for (const bool colour : {false, true})
          for (const int smoothing : {0, 1, 2})
            for (const Layout layout : {Layout::kContiguous, Layout::kPadded, Layout::kFlipped}) {
              const std::uint32_t seed = static_cast<std::uint32_t>(rng());
              const int maxv = type == PixelType::kU8 ? 255 : 65535;
              auto img = MakeImage(sz[0], sz[1], channels, type, layout, [&](int x, int y, int c) {
                return static_cast<int>(test::Hash(seed, x, y, c) % static_cast<unsigned>(maxv + 1));
              });
              const auto ref = FilterImageReference(img.view, colour, smoothing);
              const auto got = RunFilter(img.view, colour, smoothing, nullptr);
              ASSERT_EQ(got.channels(), (colour && channels >= 3) ? 3 : 1);
              ASSERT_TRUE(got == ref) << sz[0] << "x" << sz[1] << "x" << channels << " " << PixelTypeName(type)
                                      << " colour " << colour << " smoothing " << smoothing << " "
                                      << test::LayoutName(layout);
            }
}

TEST(LineFilter, GreyIsTheIntegerFormula) {
  // (r + 2g + b + 2) >> 2, including the rounding at .5 and the uint16 range.
  const int px[][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {255, 255, 255}, {10, 20, 31}, {3, 0, 0}};
  for (const auto& p : px) {
    std::uint8_t row[3] = {static_cast<std::uint8_t>(p[0]), static_cast<std::uint8_t>(p[1]),
                           static_cast<std::uint8_t>(p[2])};
    LineFilter f(1, 3, PixelType::kU8, false, 0);
    ASSERT_TRUE(f.Push(row));
    EXPECT_EQ(f.Row()[0], (p[0] + 2 * p[1] + p[2] + 2) >> 2);
  }
  std::uint16_t row16[4] = {65535, 65535, 65535, 7};  // alpha ignored
  LineFilter f(1, 4, PixelType::kU16, false, 0);
  ASSERT_TRUE(f.Push(row16));
  EXPECT_EQ(f.Row()[0], 65535);
}

TEST(LineFilter, ImpulseResponseIsTheRoundedBinomialKernel) {
  // A single bright pixel of value 2^8 * 16 spreads as w_i w_j * 16 (exact, no rounding).
  for (const int smoothing : {1, 2}) {
    const int n = 9, c0 = 4;
    const int peak = smoothing == 1 ? 16 * 16 : 256 * 16;
    auto img = MakeImage(n, n, 1, PixelType::kU16, Layout::kContiguous,
                         [&](int x, int y, int) { return x == c0 && y == c0 ? peak : 0; });
    const auto out = RunFilter(img.view, false, smoothing, nullptr);
    const int w3[3] = {1, 2, 1}, w5[5] = {1, 4, 6, 4, 1};
    const int r = smoothing;
    const int total = smoothing == 1 ? 16 : 256;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int dx = x - c0, dy = y - c0;
        int expect = 0;
        if (std::abs(dx) <= r && std::abs(dy) <= r) {
          const int wx = smoothing == 1 ? w3[dx + r] : w5[dx + r];
          const int wy = smoothing == 1 ? w3[dy + r] : w5[dy + r];
          expect = wx * wy * peak / total;
        }
        EXPECT_EQ(out.at(x, y), expect) << "smoothing " << smoothing << " at " << x << "," << y;
      }
  }
}

TEST(LineFilter, ConstantStaysConstantAndRoundsHalfUp) {
  auto img = MakeImage(6, 5, 1, PixelType::kU8, Layout::kContiguous, [](int, int, int) { return 77; });
  for (const int s : {0, 1, 2}) {
    const auto out = RunFilter(img.view, false, s, nullptr);
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 6; ++x) EXPECT_EQ(out.at(x, y), 77);
  }
  // Row [0 0 1], one row high: vertical sums are 4 * p = [0 0 4] (replicated rows).
  auto step = MakeImage(3, 1, 1, PixelType::kU8, Layout::kContiguous, [](int x, int, int) { return x == 2 ? 1 : 0; });
  const auto out = RunFilter(step.view, false, 1, nullptr);
  EXPECT_EQ(out.at(0, 0), 0);
  EXPECT_EQ(out.at(1, 0), 0);  // 0 + 2*0 + 4 = 4 -> (4 + 8) >> 4 = 0 (0.25 rounds down)
  EXPECT_EQ(out.at(2, 0), 1);  // 0 + 2*4 + 4 (replicated) = 12 -> (12 + 8) >> 4 = 1 (0.75 rounds up)
}

TEST(LineFilter, DelayIsTheRadius) {
  auto img = MakeImage(4, 7, 1, PixelType::kU8, Layout::kContiguous, [](int x, int y, int) { return x * y; });
  for (const int s : {0, 1, 2}) {
    std::vector<int> at;
    RunFilter(img.view, false, s, &at);
    ASSERT_EQ(at.size(), 7u);
    for (int y = 0; y < 7; ++y) {
      const int expect = y + s + 1 <= 7 ? y + s + 1 : -1;  // -1: produced by Flush()
      EXPECT_EQ(at[static_cast<std::size_t>(y)], expect) << "smoothing " << s << " row " << y;
    }
  }
}

TEST(LineFilter, ResetStartsANewFrame) {
  auto a = MakeImage(5, 4, 1, PixelType::kU8, Layout::kContiguous, [](int x, int y, int) { return 9 * x + 40 * y; });
  LineFilter f(5, 1, PixelType::kU8, false, 2);
  f.Push(a.view.row<std::uint8_t>(0));
  f.Push(a.view.row<std::uint8_t>(1));
  f.Reset();
  EXPECT_EQ(f.rows_in(), 0);
  EXPECT_FALSE(f.Flush());
  // After the reset the frame is the same as with a new filter.
  std::vector<std::uint16_t> got;
  for (int y = 0; y < 4; ++y)
    if (f.Push(a.view.row<std::uint8_t>(y))) got.insert(got.end(), f.Row(), f.Row() + 5);
  while (f.Flush()) got.insert(got.end(), f.Row(), f.Row() + 5);
  const auto ref = FilterImageReference(a.view, false, 2);
  ASSERT_EQ(got.size(), ref.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], ref.data()[i]);
}

TEST(LineFilter, RejectsBadArguments) {
  EXPECT_THROW(LineFilter(0, 1, PixelType::kU8, false, 0), InvalidArgument);
  EXPECT_THROW(LineFilter(4, 2, PixelType::kU8, false, 0), TypeMismatch);
  EXPECT_THROW(LineFilter(4, 1, PixelType::kF32, false, 0), TypeMismatch);
  EXPECT_THROW(LineFilter(4, 1, PixelType::kU8, false, 3), InvalidArgument);
  EXPECT_THROW(LineFilter(4, 1, PixelType::kU8, false, -1), InvalidArgument);
  LineFilter f(4, 1, PixelType::kU8, false, 0);
  const std::uint16_t row16[4] = {};
  EXPECT_THROW(f.Push(row16), TypeMismatch);
}

}  // namespace
}  // namespace segstereo
