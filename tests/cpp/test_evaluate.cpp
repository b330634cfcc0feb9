#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "segstereo/evaluate.hpp"
#include "segstereo/io.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

const float kInf = std::numeric_limits<float>::infinity();

DisparityImage FromRows(const std::vector<std::vector<float>>& rows) {
  DisparityImage img(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()));
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) img.at(x, y) = rows[y][x];
  return img;
}

Image<std::uint8_t> MaskFromRows(const std::vector<std::vector<int>>& rows) {
  Image<std::uint8_t> img(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()));
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) img.at(x, y) = static_cast<std::uint8_t>(rows[y][x]);
  return img;
}

// Every number below is worked out by hand in the comments.
TEST(Evaluate, HandComputedSmallCase) {
  // gt (+inf = unknown, not evaluated) and prediction (+inf = invalid).
  const DisparityImage gt = FromRows({{10, 10, 10, 10}, {20, 20, kInf, 40}});
  const DisparityImage d = FromRows({{10.25f, 10.75f, 11.5f, kInf}, {23.5f, 16, 5, 40.125f}});
  // Evaluated: 7 pixels. Errors: 0.25 0.75 1.5 (invalid) 3.5 4 0.125; n_valid = 6.
  const EvalResult r = Evaluate(d.view(), gt.view(), ImageView());
  EXPECT_EQ(r.n, 7);
  EXPECT_EQ(r.n_valid, 6);
  EXPECT_DOUBLE_EQ(r.bad0_5, 100.0 * 5 / 7);  // 0.75 1.5 3.5 4 + invalid
  EXPECT_DOUBLE_EQ(r.bad1_0, 100.0 * 4 / 7);  // 1.5 3.5 4 + invalid
  EXPECT_DOUBLE_EQ(r.bad2_0, 100.0 * 3 / 7);  // 3.5 4 + invalid
  EXPECT_DOUBLE_EQ(r.bad4_0, 100.0 * 1 / 7);  // 4 is not > 4: only the invalid one
  EXPECT_DOUBLE_EQ(r.invalid, 100.0 * 1 / 7);
  EXPECT_DOUBLE_EQ(r.density, 100.0 * 6 / 7);
  EXPECT_DOUBLE_EQ(r.avgerr, 10.125 / 6);                      // (0.25+0.75+1.5+3.5+4+0.125)/6
  EXPECT_DOUBLE_EQ(r.rms, std::sqrt(31.140625 / 6));            // squares: .0625 .5625 2.25 12.25 16 .015625
  // Sorted errors 0.125 0.25 0.75 1.5 3.5 4: A50 = 3rd (ceil(3)), A90/A95/A99 = 6th (ceil(5.4/5.7/5.94)).
  EXPECT_EQ(r.a50, 0.75);
  EXPECT_EQ(r.a90, 4.0);
  EXPECT_EQ(r.a95, 4.0);
  EXPECT_EQ(r.a99, 4.0);
  // D1: 3.5 (> 3 and > 5% of 20 = 1) and 4 (> 3 and > 1) + invalid = 3 of 7.
  EXPECT_DOUBLE_EQ(r.d1, 100.0 * 3 / 7);
}

TEST(Evaluate, D1NeedsBothTheAbsoluteAndTheRelativeTest) {
  const DisparityImage gt = FromRows({{100, 100, 100, 10}});
  const DisparityImage d = FromRows({{96, 94, 103.5f, 13.5f}});
  // Errors 4 (4 < 5% of 100), 6 (> 3 and > 5), 3.5 (< 5), 3.5 (> 3 and > 0.5): 2 of 4.
  const EvalResult r = Evaluate(d.view(), gt.view(), ImageView());
  EXPECT_DOUBLE_EQ(r.d1, 50.0);
  EXPECT_DOUBLE_EQ(r.bad2_0, 100.0);
}

TEST(Evaluate, QuantilesAreLowerNearestRank) {
  // Errors 1..n (gt 0, prediction i): A_p = ceil(p * n / 100)-th smallest.
  struct Case {
    int n;
    double a50, a90, a95, a99;
  };
  const Case cases[] = {
      {1, 1, 1, 1, 1},
      {7, 4, 7, 7, 7},          // ceil(3.5)=4, ceil(6.3)=7, ceil(6.65)=7, ceil(6.93)=7
      {20, 10, 18, 19, 20},     // exact ranks 10, 18, 19; ceil(19.8)=20
      {100, 50, 90, 95, 99},    // exact ranks
      {101, 51, 91, 96, 100},   // ceil(50.5), ceil(90.9), ceil(95.95), ceil(99.99)
  };
  for (const Case& c : cases) {
    DisparityImage gt(c.n, 1, 1, 0.0f), d(c.n, 1);
    // Shuffled so that the order of pixels cannot matter.
    std::vector<int> values(c.n);
    for (int i = 0; i < c.n; ++i) values[i] = i + 1;
    std::shuffle(values.begin(), values.end(), std::mt19937(c.n));
    for (int i = 0; i < c.n; ++i) d.at(i, 0) = static_cast<float>(values[i]);
    const EvalResult r = Evaluate(d.view(), gt.view(), ImageView());
    EXPECT_EQ(r.a50, c.a50) << c.n;
    EXPECT_EQ(r.a90, c.a90) << c.n;
    EXPECT_EQ(r.a95, c.a95) << c.n;
    EXPECT_EQ(r.a99, c.a99) << c.n;
  }
}

TEST(Evaluate, MaskSelectsOnly255) {
  const DisparityImage gt = FromRows({{10, 10, 10, 10}});
  const DisparityImage d = FromRows({{10, 15, 15, kInf}});
  const Image<std::uint8_t> mask = MaskFromRows({{255, 128, 0, 255}});
  // Evaluated: pixels 0 (error 0) and 3 (invalid).
  const EvalResult r = Evaluate(d.view(), gt.view(), mask.view());
  EXPECT_EQ(r.n, 2);
  EXPECT_EQ(r.n_valid, 1);
  EXPECT_DOUBLE_EQ(r.bad2_0, 50.0);
  EXPECT_DOUBLE_EQ(r.invalid, 50.0);
  EXPECT_DOUBLE_EQ(r.avgerr, 0.0);
  // Without the mask the two 5-px errors count too.
  const EvalResult all = Evaluate(d.view(), gt.view(), ImageView());
  EXPECT_EQ(all.n, 4);
  EXPECT_DOUBLE_EQ(all.bad2_0, 75.0);
}

// Only 0, 128 and 255 are mask values: a 0/1 mask (255 never met) would
// evaluate nothing and give NaN metrics without a word.
TEST(Evaluate, MaskValuesOutsideTheConventionAreRefused) {
  const DisparityImage gt = FromRows({{10, 10, 10, 10}});
  const DisparityImage d = FromRows({{10, 15, 15, kInf}});
  struct Case {
    std::vector<int> mask;
    std::vector<std::string> needles;
  };
  const Case cases[] = {
      {{1, 0, 0, 1}, {"mask", "1 (2 pixels)", "255 = evaluate"}},
      {{1, 254, 255, 0}, {"1 (1 pixel)", "254 (1 pixel)"}},
      {{127, 128, 129, 255}, {"127 (1 pixel)", "129 (1 pixel)"}},
  };
  for (const Case& c : cases) {
    const Image<std::uint8_t> mask = MaskFromRows({c.mask});
    try {
      Evaluate(d.view(), gt.view(), mask.view());
      ADD_FAILURE() << "mask accepted: " << ::testing::PrintToString(c.mask);
    } catch (const InvalidArgument& e) {
      for (const std::string& n : c.needles)
        EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << "'" << n << "' not in: " << e.what();
    }
  }
  // Many odd values: the first eight are named, the rest counted.
  Image<std::uint8_t> ramp(256, 1);
  for (int x = 0; x < 256; ++x) ramp.at(x, 0) = static_cast<std::uint8_t>(x);
  const DisparityImage flat(256, 1, 1, 1.0f);
  try {
    Evaluate(flat.view(), flat.view(), ramp.view());
    ADD_FAILURE() << "ramp mask accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("1 (1 pixel), 2 (1 pixel)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("and 245 other values"), std::string::npos) << e.what();
  }
  // Every allowed value, also in a mask where 255 is absent (nothing to evaluate is then true).
  const Image<std::uint8_t> none = MaskFromRows({{0, 128, 0, 128}});
  const EvalResult r = Evaluate(d.view(), gt.view(), none.view());
  EXPECT_EQ(r.n, 0);
}

TEST(Evaluate, FullResolutionUnitsScaleTheErrors) {
  const DisparityImage gt = FromRows({{10, 10, 10, 30}});
  const DisparityImage d = FromRows({{10.125f, 10.25f, 10.5f, 31.25f}});
  // Own units: errors 0.125 0.25 0.5 1.25.
  const EvalResult own = Evaluate(d.view(), gt.view(), ImageView());
  EXPECT_DOUBLE_EQ(own.bad0_5, 25.0);
  EXPECT_DOUBLE_EQ(own.avgerr, 2.125 / 4);
  EXPECT_DOUBLE_EQ(own.d1, 0.0);
  // scale 0.25 (quarter size): errors x4 = 0.5 1 2 5.
  EvalOptions o;
  o.scale = 0.25;
  o.full_resolution_units = true;
  const EvalResult full = Evaluate(d.view(), gt.view(), ImageView(), o);
  EXPECT_DOUBLE_EQ(full.bad0_5, 75.0);  // 1 2 5
  EXPECT_DOUBLE_EQ(full.bad1_0, 50.0);  // 2 5
  EXPECT_DOUBLE_EQ(full.bad2_0, 25.0);  // 5
  EXPECT_DOUBLE_EQ(full.bad4_0, 25.0);  // 5
  EXPECT_DOUBLE_EQ(full.avgerr, 8.5 / 4);
  EXPECT_DOUBLE_EQ(full.rms, std::sqrt((0.25 + 1 + 4 + 25) / 4.0));
  EXPECT_EQ(full.a50, 1.0);
  EXPECT_EQ(full.a99, 5.0);
  // D1's relative test is unscaled: 1.25 is not > 5% of 30 = 1.5, although 5 > 3.
  EXPECT_DOUBLE_EQ(full.d1, 0.0);
  // scale alone changes nothing.
  o.full_resolution_units = false;
  EXPECT_DOUBLE_EQ(Evaluate(d.view(), gt.view(), ImageView(), o).bad0_5, 25.0);
}

TEST(Evaluate, NonFinitePredictionsAreInvalidAndNonFiniteGtIsSkipped) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const DisparityImage gt = FromRows({{1, 1, 1, nan, -kInf, 1}});
  const DisparityImage d = FromRows({{1, nan, -kInf, 1, 1, kInf}});
  const EvalResult r = Evaluate(d.view(), gt.view(), ImageView());
  EXPECT_EQ(r.n, 4);
  EXPECT_EQ(r.n_valid, 1);
  EXPECT_DOUBLE_EQ(r.invalid, 75.0);
  EXPECT_DOUBLE_EQ(r.bad0_5, 75.0);
  EXPECT_DOUBLE_EQ(r.d1, 75.0);
}

TEST(Evaluate, NothingEvaluatedGivesNan) {
  const DisparityImage gt(3, 2, 1, kInf), d(3, 2, 1, 1.0f);
  const EvalResult r = Evaluate(d.view(), gt.view(), ImageView());
  EXPECT_EQ(r.n, 0);
  EXPECT_TRUE(std::isnan(r.bad2_0));
  EXPECT_TRUE(std::isnan(r.avgerr));
  EXPECT_TRUE(std::isnan(r.a50));
  // Evaluated pixels but no valid prediction: percentages defined, errors NaN.
  const DisparityImage gt2(3, 2, 1, 1.0f), d2(3, 2, 1, kInf);
  const EvalResult r2 = Evaluate(d2.view(), gt2.view(), ImageView());
  EXPECT_DOUBLE_EQ(r2.invalid, 100.0);
  EXPECT_DOUBLE_EQ(r2.density, 0.0);
  EXPECT_TRUE(std::isnan(r2.rms));
}

TEST(Evaluate, ViewsWithAnyStrideGiveTheSameResult) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 50.0f);
  DisparityImage gt(9, 7), d(9, 7);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    gt.data()[i] = i % 5 == 0 ? kInf : u(rng);
    d.data()[i] = i % 7 == 0 ? kInf : u(rng);
  }
  const EvalResult ref = Evaluate(d.view(), gt.view(), ImageView());
  // Both flipped vertically: the same pixel pairs, visited in another order.
  const ImageView gt_f(gt.row(6), 9, 7, 1, PixelType::kF32, -gt.stride_bytes());
  const ImageView d_f(d.row(6), 9, 7, 1, PixelType::kF32, -d.stride_bytes());
  const EvalResult flipped = Evaluate(d_f, gt_f, ImageView());
  EXPECT_EQ(flipped.n, ref.n);
  EXPECT_DOUBLE_EQ(flipped.bad1_0, ref.bad1_0);
  EXPECT_DOUBLE_EQ(flipped.avgerr, ref.avgerr);
  EXPECT_EQ(flipped.a90, ref.a90);
}

TEST(Evaluate, PropertiesOnRandomInputs) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 40), h = 1 + static_cast<int>(rng() % 30);
    DisparityImage gt(w, h), d(w, h);
    Image<std::uint8_t> mask(w, h);
    std::uniform_real_distribution<float> u(0.0f, 100.0f), e(-6.0f, 6.0f);
    for (std::size_t i = 0; i < gt.size(); ++i) {
      gt.data()[i] = rng() % 6 == 0 ? kInf : u(rng);
      d.data()[i] = rng() % 9 == 0 ? kInf : gt.data()[i] + e(rng);
      mask.data()[i] = static_cast<std::uint8_t>(rng() % 3 == 0 ? 128 : 255);
    }
    const EvalResult r = Evaluate(d.view(), gt.view(), mask.view());
    if (r.n == 0) continue;
    EXPECT_GE(r.bad0_5, r.bad1_0);
    EXPECT_GE(r.bad1_0, r.bad2_0);
    EXPECT_GE(r.bad2_0, r.bad4_0);
    EXPECT_GE(r.bad4_0, r.invalid);
    EXPECT_DOUBLE_EQ(r.invalid + r.density, 100.0);
    if (r.n_valid > 0) {
      EXPECT_LE(r.a50, r.a90);
      EXPECT_LE(r.a90, r.a95);
      EXPECT_LE(r.a95, r.a99);
      EXPECT_LE(r.avgerr, r.rms + 1e-12);  // mean <= root mean square
    }
    // Scaling every error by 1/scale scales avgerr and rms.
    EvalOptions o;
    o.scale = 0.5;
    o.full_resolution_units = true;
    const EvalResult s = Evaluate(d.view(), gt.view(), mask.view(), o);
    EXPECT_EQ(s.n, r.n);
    if (r.n_valid > 0) {
      EXPECT_NEAR(s.avgerr, 2 * r.avgerr, 1e-9 * (1 + r.avgerr));
      EXPECT_EQ(s.a90, 2 * r.a90);
    }
  }
}

TEST(Evaluate, BadInputs) {
  const DisparityImage a(4, 3), b(4, 2), c(3, 3);
  EXPECT_THROW(Evaluate(a.view(), b.view(), ImageView()), InvalidArgument);
  EXPECT_THROW(Evaluate(a.view(), c.view(), ImageView()), InvalidArgument);
  const Image<std::uint8_t> m(4, 2), u8(4, 3);
  EXPECT_THROW(Evaluate(a.view(), a.view(), m.view()), InvalidArgument);
  EXPECT_THROW(Evaluate(u8.view(), a.view(), ImageView()), TypeMismatch);
  EXPECT_THROW(Evaluate(a.view(), u8.view(), ImageView()), TypeMismatch);
  EXPECT_THROW(Evaluate(a.view(), a.view(), a.view()), TypeMismatch);  // float mask
  const Image<float> three(4, 3, 3);
  EXPECT_THROW(Evaluate(three.view(), a.view(), ImageView()), TypeMismatch);
  const DisparityImage empty;
  EXPECT_THROW(Evaluate(empty.view(), empty.view(), ImageView()), InvalidArgument);
  EvalOptions o;
  for (double s : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o.scale = s;
    EXPECT_THROW(o.Check(), InvalidArgument) << s;
    EXPECT_THROW(Evaluate(a.view(), a.view(), ImageView(), o), InvalidArgument);
  }
  try {
    Evaluate(a.view(), b.view(), ImageView());
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("4x3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4x2"), std::string::npos) << e.what();
  }
}

TEST(Evaluate, GroundTruthAgainstItselfIsPerfect) {
  SEGSTEREO_REQUIRE_DATA(gt_path, "middlebury2014_Q/Teddy/disp0GT.pfm");
  SEGSTEREO_REQUIRE_DATA(mask_path, "middlebury2014_Q/Teddy/mask0nocc.png");
  const Image<float> gt = ReadPfm(gt_path);
  const LoadedImage mask = ReadImage(mask_path, ReadMode::kGrey);
  const EvalResult r = Evaluate(gt.view(), gt.view(), mask.view());
  EXPECT_GT(r.n, 100000);
  EXPECT_EQ(r.bad0_5, 0.0);
  EXPECT_EQ(r.invalid, 0.0);
  EXPECT_EQ(r.avgerr, 0.0);
  EXPECT_EQ(r.a99, 0.0);
  // Shifting by 1.5 px makes every pixel bad at 0.5 and 1, none at 2.
  Image<float> shifted = gt;
  for (std::size_t i = 0; i < shifted.size(); ++i) shifted.data()[i] += 1.5f;
  const EvalResult s = Evaluate(shifted.view(), gt.view(), mask.view());
  EXPECT_EQ(s.bad1_0, 100.0);
  EXPECT_EQ(s.bad2_0, 0.0);
  EXPECT_NEAR(s.avgerr, 1.5, 1e-5);
}

}  // namespace
}  // namespace segstereo
