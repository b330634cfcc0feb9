#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include "segstereo/errors.hpp"
#include "segstereo/evaluate.hpp"
#include "segstereo/stereo_matcher.hpp"
#include "segstereo/synth.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

SynthScene Scene(int w, int h, unsigned seed, double max_slant, double slanted_fraction, int objects = 3) {
  SynthOptions so;
  so.width = w;
  so.height = h;
  so.seed = seed;
  so.num_objects = objects;
  so.max_slant = max_slant;
  so.slanted_fraction = slanted_fraction;
  return RenderSynthScene(so);
}

EvalResult Score(const DisparityImage& d, const SynthScene& s) {
  return Evaluate(d.view(), s.gt.view(), s.nonocc.view(), EvalOptions{});
}

using testing::ExpectThrowWith;

MatcherOptions Options(const SynthScene& s, MatcherPreset preset = MatcherPreset::kAccurate) {
  MatcherOptions o = PresetMatcherOptions(preset);
  o.max_disparity = s.ndisp;
  return o;
}

// Bit-identical disparities (+inf where either is) and per-segment planes;
// `what` names the case in a failure. (Call under ASSERT_NO_FATAL_FAILURE.)
void ExpectSameOutput(const MatchResult& a, const MatchResult& b, const std::string& what) {
  ASSERT_EQ(a.disparity.size(), b.disparity.size()) << what;
  for (std::size_t i = 0; i < a.disparity.size(); ++i) {
    const float x = a.disparity.data()[i], y = b.disparity.data()[i];
    ASSERT_TRUE((std::isinf(x) && std::isinf(y)) || x == y) << what << " " << i;
  }
  ASSERT_EQ(a.planes.size(), b.planes.size()) << what;
  for (std::size_t i = 0; i < a.planes.size(); ++i)
    ASSERT_TRUE(a.planes[i].valid == b.planes[i].valid &&
                (!a.planes[i].valid ||
                 (a.planes[i].a == b.planes[i].a && a.planes[i].b == b.planes[i].b && a.planes[i].c == b.planes[i].c)))
        << what << " " << i;
}

std::size_t FiniteCount(const DisparityImage& d) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < d.size(); ++i) n += std::isfinite(d.data()[i]) ? 1 : 0;
  return n;
}

// bad1.0 (non-occluded) over five scenes of textured planes: the median must
// be under 1 % and no scene may fail badly. (The synthetic textures include
// periodic stripes and weakly textured patches; a striped object can cost a
// scene a few percent, see docs/MATCHER.md.)
void ExpectPlanesRecovered(double max_slant, double slanted_fraction, unsigned first_seed,
                           MatcherPreset preset = MatcherPreset::kAccurate) {
  std::vector<double> bad1;
  for (unsigned k = 0; k < 5; ++k) {
    SynthScene s = Scene(480, 360, first_seed + k, max_slant, slanted_fraction);
    MatchResult r = StereoMatcher(Options(s, preset)).Compute(s.left.view(), s.right.view());
    EvalResult m = Score(r.disparity, s);
    EXPECT_LT(m.invalid, 0.5);
    EXPECT_LT(m.bad1_0, 5.0) << "seed " << first_seed + k;
    bad1.push_back(m.bad1_0);
  }
  std::sort(bad1.begin(), bad1.end());
  EXPECT_LT(bad1[2], 1.0) << "median bad1.0";
}

TEST(StereoMatcher, RecoversFrontoParallelPlanes) { ExpectPlanesRecovered(0.0, 0.0, 21); }

TEST(StereoMatcher, RecoversSlantedPlanes) { ExpectPlanesRecovered(0.2, 1.0, 21); }

// The fast preset trades accuracy on real scenes; on these it must still recover the planes.
TEST(StereoMatcher, FastPresetRecoversFrontoParallelPlanes) {
  ExpectPlanesRecovered(0.0, 0.0, 21, MatcherPreset::kFast);
}

TEST(StereoMatcher, FastPresetRecoversSlantedPlanes) { ExpectPlanesRecovered(0.2, 1.0, 21, MatcherPreset::kFast); }

TEST(StereoMatcher, PresetsAreNamedStartingPoints) {
  const MatcherOptions base, accurate = PresetMatcherOptions(MatcherPreset::kAccurate),
                             fast = PresetMatcherOptions(MatcherPreset::kFast);
  EXPECT_TRUE(accurate.segmenter.colour);
  EXPECT_EQ(accurate.segmenter.colour, base.segmenter.colour);
  EXPECT_FALSE(fast.segmenter.colour);  // the one difference (docs/MATCHER.md, "Presets")
  EXPECT_EQ(fast.segmenter.run_threshold, base.segmenter.run_threshold);
  EXPECT_EQ(fast.selection.passes, base.selection.passes);
  fast.Check();
  EXPECT_EQ(ParseMatcherPreset("fast"), MatcherPreset::kFast);
  EXPECT_EQ(ParseMatcherPreset("accurate"), MatcherPreset::kAccurate);
  EXPECT_STREQ(MatcherPresetName(MatcherPreset::kFast), "fast");
  EXPECT_STREQ(MatcherPresetName(MatcherPreset::kAccurate), "accurate");
  try {
    ParseMatcherPreset("quick");
    FAIL() << "no error for an unknown preset";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'accurate' or 'fast'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("quick"), std::string::npos) << e.what();
  }
}

// What makes the preset fast: grey runs join what colour keeps apart, so
// both views have fewer segments for every later stage.
TEST(StereoMatcher, FastPresetSegmentsFewerSegmentsThanAccurate) {
  SynthScene s = Scene(480, 360, 16, 0.1, 0.5, 6);
  MatchResult a = StereoMatcher(Options(s)).Compute(s.left.view(), s.right.view());
  MatchResult f = StereoMatcher(Options(s, MatcherPreset::kFast)).Compute(s.left.view(), s.right.view());
  EXPECT_LT(f.stats.left_segments, a.stats.left_segments);
  EXPECT_LT(f.stats.right_segments, a.stats.right_segments);
}

Image<std::uint8_t> Mirror(const Image<std::uint8_t>& img) {
  Image<std::uint8_t> out(img.width(), img.height(), img.channels());
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      for (int c = 0; c < img.channels(); ++c) out.at(img.width() - 1 - x, y, c) = img.at(x, y, c);
  return out;
}

TEST(StereoMatcher, MirroredSwappedPairGivesTheRightViewDisparity) {
  SynthScene s = Scene(480, 360, 13, 0.1, 0.5);
  // Mirroring both views and swapping them makes the right view a left
  // reference with positive disparities: the result, mirrored back, is the
  // right view's disparity.
  Image<std::uint8_t> ml = Mirror(s.right), mr = Mirror(s.left);
  MatchResult r = StereoMatcher(Options(s)).Compute(ml.view(), mr.view());
  DisparityImage back(s.gt.width(), s.gt.height());
  for (int y = 0; y < back.height(); ++y)
    for (int x = 0; x < back.width(); ++x) back.at(x, y) = r.disparity.at(back.width() - 1 - x, y);
  EvalResult m = Evaluate(back.view(), s.gt_right.view(), s.nonocc_right.view(), EvalOptions{});
  EXPECT_LT(m.bad1_0, 2.0);
}

TEST(StereoMatcher, BrightnessOffsetChangesLittle) {
  SynthScene s = Scene(480, 360, 14, 0.1, 0.5);
  Image<std::uint8_t> brighter = s.right;
  for (std::size_t i = 0; i < brighter.size(); ++i)
    brighter.data()[i] = static_cast<std::uint8_t>(std::min(255, brighter.data()[i] + 20));
  StereoMatcher matcher(Options(s));
  EvalResult a = Score(matcher.Compute(s.left.view(), s.right.view()).disparity, s);
  EvalResult b = Score(matcher.Compute(s.left.view(), brighter.view()).disparity, s);
  EXPECT_LT(b.bad2_0, a.bad2_0 + 2.0);
  EXPECT_LT(b.bad2_0, 5.0);
}

// Float views in [0, 1] are matched as their uint16 copies: the same output
// as the caller's own conversion, through both Compute overloads; NaN, a
// float view beside an integer one, and a rejected pair leave *result alone.
TEST(StereoMatcher, FloatImagesMatchAsTheirUint16Copies) {
  SynthScene s = Scene(320, 240, 15, 0.1, 0.5);
  Image<float> fl(s.left.width(), s.left.height(), 3), fr(s.right.width(), s.right.height(), 3);
  Image<std::uint16_t> ul(fl.width(), fl.height(), 3), ur(fr.width(), fr.height(), 3);
  for (std::size_t i = 0; i < fl.size(); ++i) {
    fl.data()[i] = static_cast<float>(s.left.data()[i]) / 255.0f;
    fr.data()[i] = static_cast<float>(s.right.data()[i]) / 255.0f;
    ul.data()[i] = static_cast<std::uint16_t>(s.left.data()[i] * 257);  // round(u / 255 * 65535)
    ur.data()[i] = static_cast<std::uint16_t>(s.right.data()[i] * 257);
  }
  const StereoMatcher matcher(Options(s));
  const MatchResult want = matcher.Compute(ul.view(), ur.view());
  ASSERT_GT(FiniteCount(want.disparity), want.disparity.size() / 2);
  ExpectSameOutput(matcher.Compute(fl.view(), fr.view()), want, "float views");
  MatchResult into;
  matcher.Compute(fl.view(), fr.view(), &into);
  ExpectSameOutput(into, want, "float views into a result");
  EXPECT_LT(Score(into.disparity, s).bad2_0, 5.0);

  Image<float> nan = fl;
  nan.at(7, 5, 1) = std::nanf("");
  ExpectThrowWith<InvalidArgument>([&] { matcher.Compute(fl.view(), nan.view()); },
                                   {"right", "x=7", "y=5", "channel 1", "nan", "[0, 1]"});
  ExpectThrowWith<InvalidArgument>([&] { matcher.Compute(fl.view(), ul.view()); }, {"same pixel type", "float32", "uint16"});
  const float* before = into.disparity.data();
  EXPECT_THROW(matcher.Compute(nan.view(), fr.view(), &into), InvalidArgument);
  EXPECT_EQ(into.disparity.data(), before);
  ExpectSameOutput(into, want, "a rejected pair leaves the result");
}

TEST(StereoMatcher, ThreadCountGivesBitIdenticalOutput) {
  SynthScene s = Scene(400, 300, 15, 0.2, 0.5, 6);
  for (const MatcherPreset preset : {MatcherPreset::kAccurate, MatcherPreset::kFast}) {
    MatcherOptions o = Options(s, preset);
    o.threads = 1;
    MatchResult a = StereoMatcher(o).Compute(s.left.view(), s.right.view());
    o.threads = 2;
    MatchResult b = StereoMatcher(o).Compute(s.left.view(), s.right.view());
    ASSERT_EQ(a.disparity.size(), b.disparity.size());
    for (std::size_t i = 0; i < a.disparity.size(); ++i) {
      const float x = a.disparity.data()[i], y = b.disparity.data()[i];
      ASSERT_TRUE((std::isinf(x) && std::isinf(y)) || x == y) << MatcherPresetName(preset) << " " << i;
    }
  }
}

// trim_heap only returns free pages to the system: the same disparities and
// planes with it on (the default) and off, at one and two threads.
TEST(StereoMatcher, TrimmingTheHeapChangesNoOutput) {
  SynthScene s = Scene(400, 300, 15, 0.2, 0.5, 6);
  MatcherOptions o = Options(s);
  EXPECT_TRUE(o.trim_heap);
  for (int threads : {1, 2}) {
    o.threads = threads;
    o.trim_heap = true;
    const MatchResult a = StereoMatcher(o).Compute(s.left.view(), s.right.view());
    o.trim_heap = false;
    const MatchResult b = StereoMatcher(o).Compute(s.left.view(), s.right.view());
    ASSERT_NO_FATAL_FAILURE(ExpectSameOutput(a, b, std::to_string(threads) + " thread(s)"));
    EXPECT_GT(FiniteCount(a.disparity), a.disparity.size() / 2);
  }
}

// census_ahead only moves where the right census is computed (bands taken
// by whichever side ends first): the same disparities and planes with it
// off (the default) and on, at 1-3 threads, with and without kept buffers
// (whose census block comes from the kept pool), over two calls.
TEST(StereoMatcher, CensusAheadChangesNoOutput) {
  SynthScene s = Scene(400, 300, 15, 0.2, 0.5, 6);
  MatcherOptions o = Options(s);
  EXPECT_FALSE(o.census_ahead);
  const MatchResult ref = StereoMatcher(o).Compute(s.left.view(), s.right.view());
  EXPECT_GT(FiniteCount(ref.disparity), ref.disparity.size() / 2);
  o.census_ahead = true;
  for (int threads : {1, 2, 3})
    for (bool keep : {false, true}) {
      o.threads = threads;
      const StereoMatcher m(o, keep);
      for (int call = 0; call < 2; ++call) {
        const MatchResult r = m.Compute(s.left.view(), s.right.view());
        ASSERT_NO_FATAL_FAILURE(ExpectSameOutput(
            ref, r, std::to_string(threads) + " thread(s), keep_buffers " + std::to_string(keep)));
      }
    }
}

TEST(StereoMatcher, ResultHoldsLabelsTimingsAndStats) {
  SynthScene s = Scene(320, 240, 16, 0.1, 0.5);
  MatcherOptions o = Options(s);
  o.keep_labels = true;
  o.keep_confidence = true;
  MatchResult r = StereoMatcher(o).Compute(s.left.view(), s.right.view());
  ASSERT_EQ(r.labels.width(), 320);
  ASSERT_EQ(r.confidence.height(), 240);
  EXPECT_EQ(static_cast<std::size_t>(r.stats.left_segments), r.planes.size());
  EXPECT_EQ(r.group.size(), r.planes.size());
  EXPECT_GT(r.stats.reliable, 0);
  EXPECT_GT(r.timings.total, 0.0);
  EXPECT_GE(r.timings.total, r.timings.segmentation);
  for (int y = 0; y < 240; y += 7)
    for (int x = 0; x < 320; x += 5) {
      const float d = r.disparity.at(x, y), c = r.confidence.at(x, y);
      EXPECT_GE(c, 0.f);
      EXPECT_LE(c, 1.f);
      if (!std::isfinite(d)) {
        EXPECT_EQ(c, 0.f);
      }
      const Plane& p = r.planes[static_cast<std::size_t>(r.labels.at(x, y))];
      if (p.valid) {
        EXPECT_NEAR(d, std::clamp(p(x, y), 0.0, static_cast<double>(s.ndisp)), 1e-3);
      }
    }
}

// Without labels both views are segmented as streams (spans, sampled runs,
// adjacency and descriptors collected as segments close); with labels the
// Segments are kept. Both give the same disparity, planes and groups.
TEST(StereoMatcher, StreamedViewsGiveTheKeptSegmentsResult) {
  SynthScene s = Scene(320, 240, 19, 0.1, 0.5);
  MatcherOptions o = Options(s);
  for (int threads : {1, 2}) {
    o.threads = threads;
    o.keep_labels = false;
    const MatchResult a = StereoMatcher(o).Compute(s.left.view(), s.right.view());
    o.keep_labels = true;
    const MatchResult b = StereoMatcher(o).Compute(s.left.view(), s.right.view());
    ASSERT_TRUE(a.labels.empty());
    ASSERT_FALSE(b.labels.empty());
    ASSERT_EQ(a.group, b.group);
    ASSERT_EQ(a.planes.size(), b.planes.size());
    for (std::size_t i = 0; i < a.planes.size(); ++i) {
      ASSERT_EQ(a.planes[i].valid, b.planes[i].valid) << i;
      ASSERT_EQ(a.planes[i].c, b.planes[i].c) << i;
    }
    for (std::size_t i = 0; i < a.disparity.size(); ++i) {
      const float x = a.disparity.data()[i], y = b.disparity.data()[i];
      ASSERT_TRUE((std::isinf(x) && std::isinf(y)) || x == y) << i;
    }
  }
}

TEST(StereoMatcher, LeftRightCheckInvalidatesOcclusions) {
  SynthScene s = Scene(400, 300, 17, 0.1, 0.5, 6);
  MatcherOptions o = Options(s);
  MatchResult plain = StereoMatcher(o).Compute(s.left.view(), s.right.view());
  o.lr_check = true;
  MatchResult checked = StereoMatcher(o).Compute(s.left.view(), s.right.view());
  int invalid_plain = 0, invalid_checked = 0, invalid_occluded = 0, occluded = 0;
  for (std::size_t i = 0; i < plain.disparity.size(); ++i) {
    invalid_plain += !std::isfinite(plain.disparity.data()[i]);
    const bool inv = !std::isfinite(checked.disparity.data()[i]);
    invalid_checked += inv;
    if (s.nonocc.data()[i] != 255) {
      ++occluded;
      invalid_occluded += inv;
    }
  }
  EXPECT_GT(invalid_checked, invalid_plain);
  // Occluded pixels are invalidated far more often than the rest.
  const double rate_occ = static_cast<double>(invalid_occluded) / occluded;
  const double rate_all = static_cast<double>(invalid_checked) / static_cast<double>(plain.disparity.size());
  EXPECT_GT(rate_occ, 2 * rate_all);
  EXPECT_GT(checked.timings.lr_check, 0.0);
}

TEST(StereoMatcher, LargeDisparitiesWithoutAPixelBound) {
  // 800+ px disparities: only the hypotheses in edges bound the search.
  SynthOptions so;
  so.width = 2400;
  so.height = 160;
  so.seed = 21;
  so.num_objects = 2;
  so.min_disparity = 780;
  so.max_disparity = 840;
  SynthScene s = RenderSynthScene(so);
  MatcherOptions o;  // no max_disparity
  MatchResult r = StereoMatcher(o).Compute(s.left.view(), s.right.view());
  EvalResult m = Score(r.disparity, s);
  EXPECT_LT(m.bad2_0, 10.0);
  EXPECT_GT(m.a50, 0.0);
}

TEST(StereoMatcher, BadInputGivesClearErrors) {
  Image<std::uint8_t> a(50, 40, 3), b(50, 41, 3), g(50, 40, 1), empty;
  Image<std::uint16_t> a16(50, 40, 3);
  Image<float> f(50, 40, 1, 3.0f);  // 0-255 data as float: outside [0, 1]
  StereoMatcher m;
  EXPECT_THROW(m.Compute(a.view(), b.view()), InvalidArgument);
  EXPECT_THROW(m.Compute(a.view(), g.view()), InvalidArgument);
  EXPECT_THROW(m.Compute(a.view(), a16.view()), InvalidArgument);
  EXPECT_THROW(m.Compute(empty.view(), empty.view()), InvalidArgument);
  ExpectThrowWith<InvalidArgument>([&] { m.Compute(f.view(), f.view()); }, {"left", "[0, 1]", "divide by 255"});
  MatcherOptions o;
  o.min_disparity = 10;
  o.max_disparity = 5;
  EXPECT_THROW(StereoMatcher{o}, InvalidArgument);
  o = MatcherOptions{};
  o.threads = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o.threads = kMaxThreads;
  EXPECT_NO_THROW(o.Check());
  for (int threads : {kMaxThreads + 1, 1 << 29, std::numeric_limits<int>::max()}) {
    o.threads = threads;
    ExpectThrowWith<InvalidArgument>([&] { o.Check(); }, {"MatcherOptions.threads", std::to_string(threads), "1024"});
  }
  o = MatcherOptions{};
  o.scanline.candidates = ScanlineOptions::kMaxCandidates + 1;
  ExpectThrowWith<InvalidArgument>([&] { o.Check(); }, {"candidates", "4097"});
  o = MatcherOptions{};
  o.refine.radius = 100000000;
  ExpectThrowWith<InvalidArgument>([&] { o.Check(); }, {"radius", "100000000"});
  o = MatcherOptions{};
  o.min_disparity = std::nan("");
  EXPECT_THROW(o.Check(), InvalidArgument);
  // A 1x1 pair works (nothing to match: +inf).
  Image<std::uint8_t> one(1, 1, 3, 7);
  MatchResult r = m.Compute(one.view(), one.view());
  EXPECT_EQ(r.disparity.width(), 1);
}

// A pipeline that cannot start its threads (an address-space limit leaving
// room for about two stacks; threads = 64 on a small pair) must throw
// std::system_error, not end the process. Exit codes as in test_parallel.
int ComputeUnderALimit() {
  const SynthScene s = Scene(160, 120, 41, 0.0, 0.0);
  MatcherOptions o = Options(s);
  o.threads = 1;
  StereoMatcher(o).Compute(s.left.view(), s.right.view());  // warm-up: the heap's later needs are there
  o.threads = 64;
  const StereoMatcher m(o);
  return testing::ThreadStartFailure([&] { m.Compute(s.left.view(), s.right.view()); });
}

TEST(StereoMatcher, ThreadsThatCannotStartAreAnError) {
  EXPECT_EXIT(std::_Exit(ComputeUnderALimit()), ::testing::ExitedWithCode(0), "");
}

void ExpectSameDisparity(const DisparityImage& a, const DisparityImage& b) {
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const float x = a.data()[i], y = b.data()[i];
    ASSERT_TRUE((std::isinf(x) && std::isinf(y)) || x == y) << i;
  }
}

TEST(StereoMatcher, KeptBuffersDoNotChangeTheOutput) {
  // Frames of two sizes in turn through one matcher (its census image is
  // above the pool's 2 MiB threshold at both): each equals a fresh matcher's.
  SynthScene big = Scene(1024, 640, 31, 0.2, 0.5, 6), small = Scene(800, 700, 32, 0.0, 0.0, 4);
  for (int threads : {1, 2}) {
    MatcherOptions o = Options(big);
    o.max_disparity = std::max(big.ndisp, small.ndisp);
    o.threads = threads;
    const StereoMatcher m(o, /*keep_buffers=*/true);
    EXPECT_TRUE(m.keeps_buffers());
    EXPECT_EQ(m.kept_bytes(), 0u);
    const StereoMatcher plain(o);  // the default keeps nothing
    EXPECT_FALSE(plain.keeps_buffers());
    const MatchResult fresh_big = plain.Compute(big.left.view(), big.right.view());
    EXPECT_EQ(plain.kept_bytes(), 0u);
    const MatchResult fresh_small = plain.Compute(small.left.view(), small.right.view());
    for (int frame = 0; frame < 4; ++frame) {
      const SynthScene& s = frame % 2 ? small : big;
      {
        const MatchResult r = m.Compute(s.left.view(), s.right.view());
        ExpectSameDisparity(r.disparity, (frame % 2 ? fresh_small : fresh_big).disparity);
        EXPECT_EQ(r.group, (frame % 2 ? fresh_small : fresh_big).group);
      }
      // The census block became the disparity's, which went back when freed.
      EXPECT_GE(m.kept_bytes(), std::size_t{1024} * 640 * 4 / 2);
    }
    const_cast<StereoMatcher&>(m).ReleaseBuffers();
    EXPECT_EQ(m.kept_bytes(), 0u);
    // A copy starts without buffers and computes the same; a move takes them along.
    StereoMatcher a(o, true);
    a.Compute(big.left.view(), big.right.view());
    const StereoMatcher copy(a);
    EXPECT_TRUE(copy.keeps_buffers());
    EXPECT_EQ(copy.kept_bytes(), 0u);
    EXPECT_GT(a.kept_bytes(), 0u);
    ExpectSameDisparity(copy.Compute(big.left.view(), big.right.view()).disparity, fresh_big.disparity);
    const std::size_t kept = a.kept_bytes();
    StereoMatcher b = std::move(a);
    EXPECT_EQ(b.kept_bytes(), kept);
    ExpectSameDisparity(b.Compute(big.left.view(), big.right.view()).disparity, fresh_big.disparity);
  }
}

TEST(StereoMatcher, ComputeIntoAResultReusesItsDisparityStorage) {
  SynthScene s = Scene(640, 480, 33, 0.2, 0.5, 5), other = Scene(320, 240, 34, 0.0, 0.0, 3);
  MatcherOptions o = Options(s);
  o.max_disparity = std::max(s.ndisp, other.ndisp);
  const StereoMatcher m(o, true);
  const MatchResult ref = m.Compute(s.left.view(), s.right.view());
  MatchResult r;
  m.Compute(s.left.view(), s.right.view(), &r);
  ExpectSameDisparity(r.disparity, ref.disparity);
  EXPECT_EQ(r.planes.size(), ref.planes.size());
  const float* storage = r.disparity.data();
  m.Compute(s.left.view(), s.right.view(), &r);
  EXPECT_EQ(r.disparity.data(), storage);  // painted in place
  ExpectSameDisparity(r.disparity, ref.disparity);
  // A smaller frame fits the same storage; its result is that frame's alone.
  m.Compute(other.left.view(), other.right.view(), &r);
  EXPECT_EQ(r.disparity.data(), storage);
  ExpectSameDisparity(r.disparity, m.Compute(other.left.view(), other.right.view()).disparity);
  // Rejected inputs leave the result as it was.
  const DisparityImage before = r.disparity;
  Image<std::uint8_t> a(50, 40, 3), b(50, 41, 3);
  EXPECT_THROW(m.Compute(a.view(), b.view(), &r), InvalidArgument);
  EXPECT_TRUE(r.disparity == before);
  EXPECT_EQ(r.disparity.data(), storage);
  EXPECT_THROW(m.Compute(s.left.view(), s.right.view(), nullptr), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
