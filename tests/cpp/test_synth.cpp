// Tests of synth.hpp: the fast renderer against its brute-force oracle,
// ground truth verified by warping, the occlusion mask, determinism, sizes,
// ranges and option checking.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include "segstereo/synth.hpp"
#include "synth_internal.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

SynthOptions Small(int w, int h, std::uint64_t seed) {
  SynthOptions o;
  o.width = w;
  o.height = h;
  o.seed = seed;
  return o;
}

void ExpectSameScene(const SynthScene& a, const SynthScene& b, const std::string& what) {
  EXPECT_TRUE(a.left == b.left) << what << ": left";
  EXPECT_TRUE(a.right == b.right) << what << ": right";
  EXPECT_TRUE(a.gt == b.gt) << what << ": gt";
  EXPECT_TRUE(a.gt_right == b.gt_right) << what << ": gt_right";
  EXPECT_TRUE(a.nonocc == b.nonocc) << what << ": nonocc";
  EXPECT_TRUE(a.nonocc_right == b.nonocc_right) << what << ": nonocc_right";
  EXPECT_TRUE(a.labels == b.labels) << what << ": labels";
  EXPECT_TRUE(a.labels_right == b.labels_right) << what << ": labels_right";
  EXPECT_EQ(a.ndisp, b.ndisp) << what;
}

// ------------------------------------------------------------------ oracle

TEST(Synth, MatchesReferenceBitForBit) {
  struct Case {
    int w, h;
    std::uint64_t seed;
    int aa, channels, objects, threads;
    double slant, noise;
  };
  // Awkward sizes, every anti-aliasing mode, grey and RGB, many overlapping
  // and steeply slanted objects (interpenetrating planes exercise the envelope).
  const Case cases[] = {
      {16, 16, 1, 4, 3, 12, 1, 0.2, 1.5},   {17, 23, 2, 3, 1, 8, 2, 0.5, 0.0},
      {65, 97, 3, 1, 3, 20, 3, 0.5, 2.0},   {97, 65, 4, 2, 3, 30, 1, 0.5, 1.0},
      {64, 64, 5, 5, 1, 40, 2, 0.5, 0.0},   {80, 31, 6, 4, 3, 12, 4, 0.0, 1.5},
      {48, 36, 7, 2, 3, 200, 2, 0.5, 1.0},  // deep overlaps: the covering-set sweep
  };
  for (const Case& c : cases) {
    SynthOptions o = Small(c.w, c.h, c.seed);
    o.aa_samples = c.aa;
    o.channels = c.channels;
    o.num_objects = c.objects;
    o.threads = c.threads;
    o.max_slant = c.slant;
    o.slanted_fraction = 1.0;
    o.noise_sigma = c.noise;
    o.right_gain = 1.1;
    o.right_bias = -3.0;
    const std::string what = std::to_string(c.w) + "x" + std::to_string(c.h) + " seed " + std::to_string(c.seed);
    ExpectSameScene(RenderSynthScene(o), synth_detail::RenderSynthSceneReference(o), what);
  }
}

TEST(Synth, MatchesReferenceWithLargeDisparityRange) {
  // The right view then shows much that the left does not (x_left up to W + dmax).
  SynthOptions o = Small(48, 40, 11);
  o.min_disparity = 0.0;
  o.max_disparity = 40.0;
  o.num_objects = 25;
  ExpectSameScene(RenderSynthScene(o), synth_detail::RenderSynthSceneReference(o), "48x40 dmax 40");
}

// ------------------------------------------------------------------ determinism

TEST(Synth, DeterministicForAnyThreadCount) {
  SynthOptions o = Small(131, 77, 42);
  o.threads = 1;
  const SynthScene a = RenderSynthScene(o);
  for (int t : {2, 3, 7}) {
    o.threads = t;
    ExpectSameScene(a, RenderSynthScene(o), "threads " + std::to_string(t));
  }
  o.threads = 0;
  ExpectSameScene(a, RenderSynthScene(o), "threads 0");
}

// Rendering that cannot start its threads (an address-space limit leaving
// room for about two stacks) throws std::system_error; exit codes as in
// test_parallel.
int RenderUnderALimit() {
  SynthOptions o = Small(64, 512, 3);
  o.threads = 1;
  RenderSynthScene(o);  // warm-up: the heap's later needs are there
  o.threads = 64;       // 128 tasks of 4 rows
  return testing::ThreadStartFailure([&] { RenderSynthScene(o); }, 64);
}

TEST(Synth, ThreadsThatCannotStartAreAnError) {
  EXPECT_EXIT(std::_Exit(RenderUnderALimit()), ::testing::ExitedWithCode(0), "");
}

TEST(Synth, SeedChangesEverything) {
  SynthOptions o = Small(96, 64, 1);
  const SynthScene a = RenderSynthScene(o);
  o.seed = 2;
  const SynthScene b = RenderSynthScene(o);
  EXPECT_FALSE(a.left == b.left);
  EXPECT_FALSE(a.right == b.right);
  EXPECT_FALSE(a.gt == b.gt);
  EXPECT_FALSE(a.labels == b.labels);
}

TEST(Synth, NoiseIsIndependentPerView) {
  // A noise-only change (sigma) must not move the geometry, and the two views'
  // noise must differ: subtracting the noise-free views leaves different residuals.
  SynthOptions o = Small(64, 48, 3);
  o.noise_sigma = 0.0;
  const SynthScene clean = RenderSynthScene(o);
  o.noise_sigma = 4.0;
  const SynthScene noisy = RenderSynthScene(o);
  EXPECT_TRUE(clean.gt == noisy.gt);
  EXPECT_TRUE(clean.nonocc == noisy.nonocc);
  double var_l = 0, cov = 0;
  const std::size_t n = clean.left.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double el = double(noisy.left.data()[i]) - clean.left.data()[i];
    const double er = double(noisy.right.data()[i]) - clean.right.data()[i];
    var_l += el * el;
    cov += el * er;
  }
  var_l /= double(n);
  cov /= double(n);
  EXPECT_NEAR(std::sqrt(var_l), 4.0, 0.4);     // the requested sigma
  EXPECT_LT(std::fabs(cov), 0.1 * var_l);      // uncorrelated views
}

// ------------------------------------------------------------------ sizes and options

TEST(Synth, SizesFromTheMinimumToOdd) {
  for (auto [w, h] : {std::pair{16, 16}, {17, 16}, {16, 301}, {65, 97}, {97, 65}, {1001, 17}}) {
    const SynthScene s = RenderSynthScene(Small(w, h, 5));
    for (const auto* img : {&s.left, &s.right}) {
      EXPECT_EQ(img->width(), w);
      EXPECT_EQ(img->height(), h);
      EXPECT_EQ(img->channels(), 3);
    }
    EXPECT_EQ(s.gt.width(), w);
    EXPECT_EQ(s.nonocc.height(), h);
  }
}

TEST(Synth, RejectsBadOptionsNamingTheField) {
  const std::vector<std::pair<std::string, std::function<void(SynthOptions&)>>> bad = {
      {"width", [](SynthOptions& o) { o.width = 15; }},
      {"width", [](SynthOptions& o) { o.width = 1; }},
      {"height", [](SynthOptions& o) { o.height = 0; }},
      {"num_objects", [](SynthOptions& o) { o.num_objects = -1; }},
      {"max_disparity", [](SynthOptions& o) { o.max_disparity = 700; }},
      {"min_disparity", [](SynthOptions& o) { o.min_disparity = 50, o.max_disparity = 40; }},
      {"min_disparity", [](SynthOptions& o) { o.min_disparity = std::nan(""); }},
      {"min_disparity_fraction", [](SynthOptions& o) { o.min_disparity_fraction = 0.2; }},
      {"max_disparity_fraction", [](SynthOptions& o) { o.max_disparity_fraction = 1.5; }},
      {"slanted_fraction", [](SynthOptions& o) { o.slanted_fraction = -0.1; }},
      {"max_slant", [](SynthOptions& o) { o.max_slant = 0.9; }},
      {"noise_sigma", [](SynthOptions& o) { o.noise_sigma = -1; }},
      {"noise_sigma", [](SynthOptions& o) { o.noise_sigma = std::nan(""); }},
      {"aa_samples", [](SynthOptions& o) { o.aa_samples = 0; }},
      {"aa_samples", [](SynthOptions& o) { o.aa_samples = 17; }},
      {"channels", [](SynthOptions& o) { o.channels = 4; }},
      {"texture_contrast", [](SynthOptions& o) { o.texture_contrast = 2; }},
      {"texture_min_wavelength", [](SynthOptions& o) { o.texture_min_wavelength = 0.5; }},
      {"texture_max_wavelength_fraction", [](SynthOptions& o) { o.texture_max_wavelength_fraction = 0; }},
      {"texture_persistence", [](SynthOptions& o) { o.texture_persistence = 0; }},
      {"weak_texture_fraction", [](SynthOptions& o) { o.weak_texture_fraction = 1.01; }},
      {"weak_texture_contrast", [](SynthOptions& o) { o.weak_texture_contrast = -0.5; }},
      {"colour_variation", [](SynthOptions& o) { o.colour_variation = 3; }},
      {"right_gain", [](SynthOptions& o) { o.right_gain = 0; }},
      {"right_bias", [](SynthOptions& o) { o.right_bias = 300; }},
      {"ndisp_margin", [](SynthOptions& o) { o.ndisp_margin = 0; }},
      {"threads", [](SynthOptions& o) { o.threads = -2; }},
      {"threads", [](SynthOptions& o) { o.threads = kMaxThreads + 1; }},
  };
  for (const auto& [field, mutate] : bad) {
    SynthOptions o;
    mutate(o);
    try {
      RenderSynthScene(o);
      ADD_FAILURE() << field << ": bad value accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("SynthOptions." + field + ":"), std::string::npos)
          << "message does not name " << field << ": " << e.what();
    }
  }
  EXPECT_NO_THROW(SynthOptions().Check());
}

// ------------------------------------------------------------------ ground truth

TEST(Synth, GroundTruthRangeAndNdisp) {
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    SynthOptions o = Small(200, 150, seed);
    o.num_objects = 20;
    o.max_slant = 0.5;
    o.slanted_fraction = 1.0;
    const SynthScene s = RenderSynthScene(o);
    const double lo = o.ResolvedMinDisparity(), hi = o.ResolvedMaxDisparity();
    float mx = 0;
    for (const Image<float>* g : {&s.gt, &s.gt_right}) {
      for (std::size_t i = 0; i < g->size(); ++i) {
        const float d = g->data()[i];
        ASSERT_TRUE(std::isfinite(d));
        // float rounding of a double in range stays within an ulp of the bound.
        ASSERT_GE(d, static_cast<float>(lo)) << "seed " << seed;
        ASSERT_LE(d, static_cast<float>(hi)) << "seed " << seed;
        ASSERT_LT(d, static_cast<float>(s.ndisp));
        mx = std::max(mx, d);
      }
    }
    EXPECT_EQ(s.ndisp, static_cast<int>(std::ceil(mx)) + o.ndisp_margin);
  }
}

TEST(Synth, GroundTruthIsSlantedNotPiecewiseConstant) {
  const SynthScene s = RenderSynthScene(Small(160, 120, 7));
  // Some surface shows different disparities at different pixels.
  std::vector<float> lo(s.surfaces.size(), HUGE_VALF), hi(s.surfaces.size(), -HUGE_VALF);
  for (int y = 0; y < s.gt.height(); ++y)
    for (int x = 0; x < s.gt.width(); ++x) {
      const auto l = static_cast<std::size_t>(s.labels.at(x, y));
      lo[l] = std::min(lo[l], s.gt.at(x, y));
      hi[l] = std::max(hi[l], s.gt.at(x, y));
    }
  int slanted = 0;
  for (std::size_t l = 0; l < lo.size(); ++l) slanted += hi[l] - lo[l] > 0.5f;
  EXPECT_GE(slanted, 1);
  // The gt is exactly the plane of the labelled surface at the pixel centre.
  for (int y = 0; y < s.gt.height(); y += 7)
    for (int x = 0; x < s.gt.width(); x += 5) {
      const SynthSurface& p = s.surfaces[static_cast<std::size_t>(s.labels.at(x, y))];
      EXPECT_FLOAT_EQ(s.gt.at(x, y), static_cast<float>(p.a * x + p.b * y + p.c));
    }
}

// Mean |left(x, y) - right(x - d(x, y), y)| over left pixels away from edges
// (3x3 labels uniform, and the same surface around the right sample), right
// sampled by linear interpolation. `disparity` maps (x, y, gt) to the tested d.
struct WarpStats {
  double mad = 0;   // mean absolute difference, grey levels (all channels)
  double curv = 0;  // mean |second difference| of the left image along x
  int n = 0;
};
WarpStats Warp(const SynthScene& s, const std::function<double(int, int, float)>& disparity) {
  WarpStats st;
  const int W = s.left.width(), H = s.left.height(), C = s.left.channels();
  for (int y = 1; y < H - 1; ++y) {
    for (int x = 2; x < W - 2; ++x) {
      if (s.nonocc.at(x, y) != 255) continue;
      const int l = s.labels.at(x, y);
      bool interior = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) interior = interior && s.labels.at(x + dx, y + dy) == l;
      const double xr_true = double(x) - s.gt.at(x, y);
      const int r0 = static_cast<int>(std::floor(xr_true));
      if (r0 < 1 || r0 + 2 >= W) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int k = r0 - 1; k <= r0 + 2; ++k) interior = interior && s.labels_right.at(k, y + dy) == l;
      if (!interior) continue;
      const double xr = x - disparity(x, y, s.gt.at(x, y));
      const int i0 = static_cast<int>(std::floor(xr));
      if (i0 < 0 || i0 + 1 >= W) continue;
      const double t = xr - i0;
      for (int c = 0; c < C; ++c) {
        const double r = (1 - t) * s.right.at(i0, y, c) + t * s.right.at(i0 + 1, y, c);
        st.mad += std::fabs(s.left.at(x, y, c) - r);
        st.curv += std::fabs(double(s.left.at(x - 1, y, c)) - 2.0 * s.left.at(x, y, c) + s.left.at(x + 1, y, c));
      }
      ++st.n;
    }
  }
  st.mad /= double(st.n) * C;
  st.curv /= double(st.n) * C;
  return st;
}

// Expected mean |difference| for the correct disparity: quantisation (two
// independent uniform errors of variance 1/12) and sensor noise (2 sigma^2)
// give a zero-mean error of that variance, mean |e| = sqrt(2/pi)*std; linear
// interpolation of the right view adds at most |f''|/8 (f'' estimated by the
// left image's second difference, which also carries noise: conservative).
double Tolerance(double sigma, double curvature) {
  return std::sqrt(2.0 / synth_detail::kPi) * std::sqrt(2.0 * sigma * sigma + 2.0 / 12.0) + curvature / 8.0;
}


// Noise-free, band limit 8 px: the tight check, which must also reject
// slightly wrong ground truth clearly. Then the default scene (noise 1.5,
// band limit 2.5 px) with the tolerance from its own sigma and curvature; its
// noise hides sub-pixel errors, so only gross ones are asserted there.
TEST(Synth, GroundTruthVerifiedByWarping) {
  for (const bool tight : {true, false}) {
    SynthOptions o = Small(320, 240, 21);
    if (tight) {
      o.noise_sigma = 0.0;
      o.texture_min_wavelength = 8.0;
    }
    const SynthScene s = RenderSynthScene(o);
    const WarpStats good = Warp(s, [](int, int, float d) { return d; });
    const double tol = Tolerance(o.noise_sigma, good.curv);
    const WarpStats plus1 = Warp(s, [](int, int, float d) { return d + 1.0; });
    const WarpStats scaled = Warp(s, [](int, int, float d) { return d * 1.05; });
    const WarpStats flipped = Warp(s, [](int, int, float d) { return -d; });
    const WarpStats half = Warp(s, [](int, int, float d) { return d + 0.5; });
    const std::string what = std::string(tight ? "tight" : "default") + ": tol " + std::to_string(tol) + " good " +
                             std::to_string(good.mad) + " +1 " + std::to_string(plus1.mad) + " *1.05 " +
                             std::to_string(scaled.mad) + " -d " + std::to_string(flipped.mad) + " +0.5 " +
                             std::to_string(half.mad);
    RecordProperty(tight ? "tight" : "default", what);  // the numbers docs/SYNTH.md quotes
    ASSERT_GT(good.n, 320 * 240 / 2);
    EXPECT_LT(good.mad, tol) << what;
    EXPECT_GT(flipped.mad, 4.0 * tol) << "wrong sign not detected; " << what;
    if (tight) {
      EXPECT_GT(plus1.mad, 2.5 * tol) << "gt+1 not detected; " << what;
      EXPECT_GT(scaled.mad, 1.5 * tol) << "gt*1.05 not detected; " << what;
      EXPECT_GT(half.mad, 1.4 * tol) << "gt+0.5 not detected; " << what;
    } else {
      EXPECT_GT(plus1.mad, 1.25 * tol) << "gt+1 not detected; " << what;
    }
  }
}

TEST(Synth, GainAndBiasApplyToTheRightViewOnly) {
  SynthOptions o = Small(160, 120, 4);
  o.noise_sigma = 0.0;
  const SynthScene a = RenderSynthScene(o);
  o.right_gain = 0.8;
  o.right_bias = 10.0;
  const SynthScene b = RenderSynthScene(o);
  EXPECT_TRUE(a.left == b.left);
  double err = 0;
  for (std::size_t i = 0; i < a.right.size(); ++i) {
    if (a.right.data()[i] == 0 || a.right.data()[i] == 255) continue;  // saturated: value unknown
    const double expect = std::clamp(std::floor(0.8 * a.right.data()[i] + 10.0 + 0.5), 0.0, 255.0);
    err = std::max(err, std::fabs(expect - b.right.data()[i]));
  }
  EXPECT_LE(err, 1.0);  // rounding of the rounded value
}

TEST(Synth, RightGroundTruthAgreesWithLeft) {
  const SynthScene s = RenderSynthScene(Small(200, 150, 9));
  // A visible left point lands at xr = x - d where the right view sees the
  // same surface with the same disparity (up to the plane's slope times the
  // distance to the nearest right pixel centre).
  int n = 0, bad = 0;
  for (int y = 0; y < s.gt.height(); ++y)
    for (int x = 0; x < s.gt.width(); ++x) {
      if (s.nonocc.at(x, y) != 255) continue;
      const double xr = double(x) - s.gt.at(x, y);
      const int k = static_cast<int>(std::lround(xr));
      if (k < 0 || k >= s.gt.width() || s.labels_right.at(k, y) != s.labels.at(x, y)) continue;
      const SynthSurface& p = s.surfaces[static_cast<std::size_t>(s.labels.at(x, y))];
      const double slope = std::fabs(p.a / (1 - p.a));
      ++n;
      bad += std::fabs(s.gt_right.at(k, y) - s.gt.at(x, y)) > slope * 0.5 + 1e-3;
    }
  EXPECT_GT(n, 200 * 150 / 2);
  EXPECT_EQ(bad, 0);
}

// ------------------------------------------------------------------ occlusion mask

TEST(Synth, OcclusionMaskIsRight) {
  SynthOptions o = Small(320, 240, 13);
  o.noise_sigma = 0.0;
  const SynthScene s = RenderSynthScene(o);
  const int W = s.gt.width(), H = s.gt.height();
  long visible = 0, occluded = 0, out_of_frame = 0, occluded_in_frame = 0;
  long occ_behind = 0, occ_other_label = 0, vis_same_label = 0;
  double occ_mad = 0, vis_mad = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::uint8_t m = s.nonocc.at(x, y);
      ASSERT_TRUE(m == 255 || m == 128) << int(m);
      const double d = s.gt.at(x, y), xr = x - d;
      if (xr < -0.5) {  // outside the right frame: always occluded
        ASSERT_EQ(m, 128) << x << "," << y;
        ++out_of_frame;
        continue;
      }
      const int k = std::clamp(static_cast<int>(std::lround(xr)), 0, W - 1);
      const int k0 = std::clamp(static_cast<int>(std::floor(xr)), 0, W - 1), k1 = std::min(W - 1, k0 + 1);
      const double t = std::clamp(xr - k0, 0.0, 1.0);
      double diff = 0;
      for (int c = 0; c < s.left.channels(); ++c)
        diff += std::fabs(s.left.at(x, y, c) - ((1 - t) * s.right.at(k0, y, c) + t * s.right.at(k1, y, c)));
      if (m == 255) {
        ++visible;
        vis_same_label += s.labels_right.at(k, y) == s.labels.at(x, y);
        vis_mad += diff;
      } else {
        ++occluded;
        ++occluded_in_frame;
        // Behind a nearer surface: the right view sees a larger disparity there.
        occ_behind += std::max(s.gt_right.at(k0, y), s.gt_right.at(k1, y)) > d;
        occ_other_label += s.labels_right.at(k, y) != s.labels.at(x, y);
        occ_mad += diff;
      }
    }
  EXPECT_GT(visible, W * H / 2);
  EXPECT_GT(occluded_in_frame, W * H / 100);
  EXPECT_GT(out_of_frame, 0);
  EXPECT_GE(double(vis_same_label), 0.98 * double(visible));
  EXPECT_GE(double(occ_behind), 0.97 * double(occluded_in_frame));
  EXPECT_GE(double(occ_other_label), 0.9 * double(occluded_in_frame));
  // Warped colours of occluded pixels do not match.
  EXPECT_GT(occ_mad / double(occluded), 4.0 * vis_mad / double(visible));
  (void)occluded;
}

TEST(Synth, RightMaskMirrorsTheLeft) {
  const SynthScene s = RenderSynthScene(Small(200, 150, 17));
  const int W = s.gt.width();
  long n = 0, agree = 0, has128 = 0;
  for (int y = 0; y < s.gt.height(); ++y)
    for (int x = 0; x < W; ++x) {
      const std::uint8_t m = s.nonocc_right.at(x, y);
      ASSERT_TRUE(m == 255 || m == 128);
      has128 += m == 128;
      const double xl = double(x) + s.gt_right.at(x, y);
      if (xl >= W - 0.5) {
        ASSERT_EQ(m, 128);  // outside the left frame
        continue;
      }
      if (m != 255) continue;
      ++n;
      agree += s.labels.at(static_cast<int>(std::lround(xl)), y) == s.labels_right.at(x, y);
    }
  EXPECT_GT(has128, 0);
  EXPECT_GE(double(agree), 0.98 * double(n));
}

// ------------------------------------------------------------------ resolution independence

TEST(Synth, SameSceneAtEveryResolution) {
  SynthOptions o = Small(160, 120, 23);
  const SynthScene a = RenderSynthScene(o);
  o.width = 320;
  o.height = 240;
  const SynthScene b = RenderSynthScene(o);
  // Pixel centre (x, y) of the small image is (2x, 2y) of the large one.
  long n = 0, same = 0;
  double err = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      ++n;
      if (a.labels.at(x, y) != b.labels.at(2 * x, 2 * y)) continue;
      ++same;
      err = std::max(err, std::fabs(2.0 * a.gt.at(x, y) - b.gt.at(2 * x, 2 * y)));
    }
  EXPECT_GE(double(same), 0.97 * double(n));
  EXPECT_LT(err, 0.05 * o.ResolvedMaxDisparity());
}

}  // namespace
}  // namespace segstereo
