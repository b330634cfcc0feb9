#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "segstereo/census.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/refiner.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

using testing::ExpectThrowWith;

Image<std::uint8_t> RandomImage(int w, int h, int c, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  Image<std::uint8_t> img(w, h, c);
  for (std::size_t i = 0; i < img.size(); ++i) img.data()[i] = static_cast<std::uint8_t>(u(rng));
  return img;
}

TEST(Census, RowEqualsPixelDefinitionOnAwkwardSizes) {
  const int sizes[][2] = {{1, 1}, {1, 7}, {9, 1}, {3, 2}, {17, 11}, {64, 5}};
  for (const std::string name : {"dense5x5", "dense7x7", "dense9x7", "sparse9x7"}) {
    const CensusPattern pat = NamedCensus(name);
    for (auto [w, h] : sizes) {
      Image<std::uint8_t> img = RandomImage(w, h, 1, static_cast<unsigned>(w * 31 + h));
      Image<std::uint16_t> grey = ToGrey16(img.view());
      std::vector<std::uint64_t> row(static_cast<std::size_t>(w));
      std::vector<std::uint16_t> scratch;
      std::vector<const std::uint16_t*> rows;
      const int ry = pat.radius_y();
      for (int y = 0; y < h; ++y) {
        rows.clear();
        for (int dy = -ry; dy <= ry; ++dy) rows.push_back(grey.row(std::clamp(y + dy, 0, h - 1)));
        CensusRow(rows.data(), w, pat, row.data(), &scratch);
        for (int x = 0; x < w; ++x)
          ASSERT_EQ(row[static_cast<std::size_t>(x)], CensusPixelReference(grey, x, y, pat))
              << name << " " << w << "x" << h << " at " << x << "," << y;
        if (pat.pairs.size() <= 32) {
          std::vector<std::uint32_t> row32(static_cast<std::size_t>(w));
          CensusRow32(rows.data(), w, pat, row32.data(), &scratch);
          for (int x = 0; x < w; ++x) ASSERT_EQ(row32[static_cast<std::size_t>(x)], row[static_cast<std::size_t>(x)]);
        } else {
          std::vector<std::uint32_t> row32(static_cast<std::size_t>(w));
          EXPECT_THROW(CensusRow32(rows.data(), w, pat, row32.data(), &scratch), InvalidArgument);
        }
      }
    }
  }
}

// The vectorised row census (8 pixels at a time, then a scalar tail) on
// 8-bit values and on the full 16-bit range
// (values above 32767 catch a signed comparison), and on a pattern whose
// pairs do not all compare with the centre.
TEST(Census, Row32OnEightAndSixteenBitValuesAndPairsAwayFromTheCentre) {
  CensusPattern odd;
  odd.name = "odd";
  for (int k = 0; k < 20; ++k) odd.pairs.push_back({(k % 5) - 2, (k / 5) % 3 - 1, 2 - (k % 4), 1 - (k % 3)});
  std::mt19937 rng(5);
  for (int top : {255, 65535})
  for (const CensusPattern& pat : {NamedCensus("dense5x5"), NamedCensus("sparse9x7"), odd}) {
    std::uniform_int_distribution<int> u(0, top);
    for (int w : {1, 7, 8, 9, 15, 16, 17, 23, 64, 77}) {
      const int h = 6;
      Image<std::uint16_t> grey(w, h);
      for (std::size_t i = 0; i < grey.size(); ++i) grey.data()[i] = static_cast<std::uint16_t>(u(rng));
      std::vector<std::uint16_t> scratch;
      std::vector<const std::uint16_t*> rows;
      std::vector<std::uint32_t> row32(static_cast<std::size_t>(w));
      const int ry = pat.radius_y();
      for (int y = 0; y < h; ++y) {
        rows.clear();
        for (int dy = -ry; dy <= ry; ++dy) rows.push_back(grey.row(std::clamp(y + dy, 0, h - 1)));
        CensusRow32(rows.data(), w, pat, row32.data(), &scratch);
        for (int x = 0; x < w; ++x)
          ASSERT_EQ(row32[static_cast<std::size_t>(x)], CensusPixelReference(grey, x, y, pat))
              << pat.name << " values up to " << top << " w " << w << " at " << x << "," << y;
      }
    }
  }
}

// The single-pixel sampler equals the definition at every pixel (the vector
// path inside, the generic one at the borders and for other patterns), on
// 8-bit and full 16-bit values (above 32767: a signed comparison fails).
TEST(Census, SamplerEqualsTheDefinitionAtEveryPixel) {
  CensusPattern odd;
  odd.name = "odd";
  for (int k = 0; k < 20; ++k) odd.pairs.push_back({(k % 5) - 2, (k / 5) % 3 - 1, 2 - (k % 4), 1 - (k % 3)});
  CensusPattern shuffled = NamedCensus("dense5x5");  // dense pixels in another bit order: not the vector path
  std::swap(shuffled.pairs[0], shuffled.pairs[7]);
  shuffled.name = "shuffled5x5";
  std::mt19937 rng(11);
  int vector_pixels = 0;
  for (int top : {255, 65535})
    for (const CensusPattern& pat : {NamedCensus("dense5x5"), DenseCensus(7, 3), DenseCensus(3, 5), DenseCensus(1, 3),
                                     NamedCensus("dense9x7"), NamedCensus("sparse9x7"), odd, shuffled}) {
      const CensusSampler sampler(pat);
      const bool dense8 = pat.radius_x() * 2 + 1 <= 8 && pat.name.rfind("dense", 0) == 0;
      std::uniform_int_distribution<int> u(0, top);
      for (int w : {1, 5, 8, 9, 13, 40}) {
        const int h = 7;
        Image<std::uint16_t> grey(w, h);
        for (std::size_t i = 0; i < grey.size(); ++i) grey.data()[i] = static_cast<std::uint16_t>(u(rng));
        std::vector<const std::uint16_t*> rows;
        const int ry = pat.radius_y();
        for (int y = 0; y < h; ++y) {
          rows.clear();
          for (int dy = -ry; dy <= ry; ++dy) rows.push_back(grey.row(std::clamp(y + dy, 0, h - 1)));
          for (int x = 0; x < w; ++x) {
            ASSERT_EQ(sampler.Pixel(rows.data(), w, x), CensusPixelReference(grey, x, y, pat))
                << pat.name << " values up to " << top << " w " << w << " at " << x << "," << y;
            vector_pixels += sampler.vectorised() && x - pat.radius_x() >= 0 && x - pat.radius_x() + 8 <= w;
          }
        }
      }
#if defined(__SSE2__)
      EXPECT_EQ(sampler.vectorised(), dense8) << pat.name;
#endif
    }
#if defined(__SSE2__)
  EXPECT_GT(vector_pixels, 1000);  // the vector path was exercised
#endif
}

// GreyRow (vectorised for 8-bit RGB) follows (r + 2g + b + 2) >> 2 at every
// width and for every input kind.
TEST(Census, GreyRowFollowsTheRuleAtEveryWidth) {
  std::mt19937 rng(9);
  for (int c : {1, 3, 4}) {
    for (int w = 1; w <= 70; w += (w < 40 ? 1 : 7)) {
      Image<std::uint8_t> img8 = RandomImage(w, 2, c, static_cast<unsigned>(w * 7 + c));
      Image<std::uint16_t> img16(w, 2, c);
      std::uniform_int_distribution<int> u(0, 65535);
      for (std::size_t i = 0; i < img16.size(); ++i) img16.data()[i] = static_cast<std::uint16_t>(u(rng));
      std::vector<std::uint16_t> out(static_cast<std::size_t>(w));
      for (int y = 0; y < 2; ++y) {
        GreyRow(img8.view(), y, out.data());
        for (int x = 0; x < w; ++x) {
          const std::uint32_t want = c == 1 ? img8.at(x, y, 0)
                                            : (std::uint32_t{img8.at(x, y, 0)} + 2u * img8.at(x, y, 1) + img8.at(x, y, 2) + 2u) >> 2;
          ASSERT_EQ(out[static_cast<std::size_t>(x)], want) << "u8 c " << c << " w " << w << " x " << x;
        }
        GreyRow(img16.view(), y, out.data());
        for (int x = 0; x < w; ++x) {
          const std::uint32_t want = c == 1 ? img16.at(x, y, 0)
                                            : (std::uint32_t{img16.at(x, y, 0)} + 2u * img16.at(x, y, 1) + img16.at(x, y, 2) + 2u) >> 2;
          ASSERT_EQ(out[static_cast<std::size_t>(x)], want) << "u16 c " << c << " w " << w << " x " << x;
        }
      }
    }
  }
}

TEST(Census, PatternsAndGrey) {
  EXPECT_EQ(DenseCensus(5, 5).pairs.size(), 24u);
  EXPECT_EQ(DenseCensus(9, 7).pairs.size(), 62u);
  EXPECT_EQ(NamedCensus("sparse9x7").pairs.size(), 20u);  // 5 columns x 4 rows, centre not on the grid
  EXPECT_EQ(DenseCensus(7, 7).radius_x(), 3);
  EXPECT_THROW(DenseCensus(9, 9), InvalidArgument);  // 80 comparisons do not fit 64 bits
  EXPECT_THROW(DenseCensus(4, 5), InvalidArgument);
  EXPECT_THROW(NamedCensus("nope"), InvalidArgument);
  Image<std::uint8_t> rgb(1, 1, 3);
  rgb.at(0, 0, 0) = 10;
  rgb.at(0, 0, 1) = 20;
  rgb.at(0, 0, 2) = 41;
  EXPECT_EQ(ToGrey16(rgb.view()).at(0, 0), (10 + 40 + 41 + 2) / 4);
}

// Right view = left view shifted by an integer disparity d (x_r = x_l - d).
void ShiftedPair(int w, int h, int d, unsigned seed, Image<std::uint8_t>* left, Image<std::uint8_t>* right) {
  Image<std::uint8_t> base = RandomImage(w + d, h, 1, seed);
  *left = Image<std::uint8_t>(w, h);
  *right = Image<std::uint8_t>(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      left->at(x, y) = base.at(x, y);
      right->at(x, y) = base.at(x + d, y);  // right(x - d) = left(x)
    }
}

TEST(Refiner, PullsAWrongPlaneToTheTrueIntegerShift) {
  Image<std::uint8_t> l, r;
  ShiftedPair(60, 30, 7, 3, &l, &r);
  DisparityImage coarse(60, 30, 1, 8.4f);  // 1.4 px off
  RefinerOptions o;
  RefinerStats st;
  DisparityImage out = RefineDisparity(l.view(), r.view(), coarse, o, &st);
  int close = 0, n = 0;
  for (int y = 3; y < 27; ++y)
    for (int x = 12; x < 57; ++x, ++n)
      if (std::abs(out.at(x, y) - 7.0f) < 0.25f) ++close;
  EXPECT_GT(close, n * 95 / 100);
  EXPECT_GT(st.refined, (st.pixels - st.outside) * 9 / 10);
  EXPECT_GT(st.outside, 0);  // the left columns whose search leaves the right view
}

TEST(Refiner, KeepsThePlaneWhenTheMinimumIsOutsideTheWindow) {
  Image<std::uint8_t> l, r;
  ShiftedPair(60, 30, 7, 4, &l, &r);
  DisparityImage coarse(60, 30, 1, 12.0f);  // 5 px off, radius 2
  RefinerOptions o;
  RefinerStats st;
  DisparityImage out = RefineDisparity(l.view(), r.view(), coarse, o, &st);
  EXPECT_GT(st.at_edge + st.ambiguous + st.outside, st.pixels * 8 / 10);
  int kept = 0;
  for (std::size_t i = 0; i < out.size(); ++i) kept += out.data()[i] == 12.0f;
  EXPECT_GE(kept, st.at_edge + st.ambiguous + st.outside);
}

TEST(Refiner, InvalidStaysInvalidAndFlatImagesKeepThePlane) {
  Image<std::uint8_t> flat(20, 10, 1, 100);
  DisparityImage coarse(20, 10, 1, 3.3f);
  coarse.at(5, 5) = std::numeric_limits<float>::infinity();
  RefinerStats st;
  DisparityImage out = RefineDisparity(flat.view(), flat.view(), coarse, RefinerOptions{}, &st);
  EXPECT_TRUE(std::isinf(out.at(5, 5)));
  EXPECT_EQ(st.refined, 0);  // no texture: no margin anywhere
  EXPECT_FLOAT_EQ(out.at(10, 2), 3.3f);
}

TEST(Refiner, StreamingEqualsReferenceOnRandomInputs) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 8; ++trial) {
    const int w = 5 + trial * 5, h = 3 + trial * 2, c = trial % 2 ? 3 : 1;
    Image<std::uint8_t> l = RandomImage(w, h, c, static_cast<unsigned>(trial));
    Image<std::uint8_t> r = RandomImage(w, h, c, static_cast<unsigned>(trial + 100));
    DisparityImage coarse(w, h);
    std::uniform_real_distribution<float> ud(0, 6);
    for (std::size_t i = 0; i < coarse.size(); ++i)
      coarse.data()[i] = (rng() % 7 == 0) ? std::numeric_limits<float>::infinity() : ud(rng);
    RefinerOptions o;
    o.radius = 1 + trial % 3;
    o.window = 1 + 2 * (trial % 3);
    o.pattern = trial % 2 ? "dense5x5" : "sparse9x7";
    o.min_margin = trial % 4 == 3 ? 0.0 : 0.02;
    DisparityImage fast = RefineDisparity(l.view(), r.view(), coarse, o);
    DisparityImage ref = RefineDisparityReference(l.view(), r.view(), coarse, o);
    for (std::size_t i = 0; i < fast.size(); ++i) {
      const float a = fast.data()[i], b = ref.data()[i];
      if (std::isinf(b))
        ASSERT_TRUE(std::isinf(a));
      else
        ASSERT_EQ(a, b) << "trial " << trial << " index " << i;
    }
  }
}

TEST(Refiner, BadInputs) {
  Image<std::uint8_t> a(10, 10), b(10, 9);
  DisparityImage d(10, 10);
  EXPECT_THROW(RefineDisparity(a.view(), b.view(), d, RefinerOptions{}), InvalidArgument);
  DisparityImage wrong(9, 10);
  EXPECT_THROW(RefineDisparity(a.view(), a.view(), wrong, RefinerOptions{}), InvalidArgument);
  RefinerOptions o;
  o.window = 4;
  EXPECT_THROW(o.Check(), InvalidArgument);
  // Upper bounds: the row buffers hold window * width * (2 * radius + 1) costs.
  o = RefinerOptions{};
  o.radius = RefinerOptions::kMaxRadius;
  o.window = RefinerOptions::kMaxWindow;
  EXPECT_NO_THROW(o.Check());
  for (int bad : {RefinerOptions::kMaxRadius + 1, 100000000}) {
    o = RefinerOptions{};
    o.radius = bad;
    ExpectThrowWith<InvalidArgument>([&] { o.Check(); }, {"RefinerOptions.radius", std::to_string(bad)});
  }
  for (int bad : {RefinerOptions::kMaxWindow + 2, 2000001}) {
    o = RefinerOptions{};
    o.window = bad;
    ExpectThrowWith<InvalidArgument>([&] { o.Check(); }, {"RefinerOptions.window"});
  }
  o = RefinerOptions{};
  o.pattern = "dense11x11";
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
