#include <gtest/gtest.h>

#include <random>
#include <string>

#include "segment_builder.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/segment_matcher.hpp"

namespace segstereo {
namespace {

using testing::MakeSegment;
using testing::Rect;

TEST(SegmentMatcher, SharedRowsFollowTheStrideRule) {
  // Strides 1 (short) and 4 (tall): only multiples of 4 are compared.
  Segment l = Rect(0, 50, 80, 10, 20, {100, 100, 100});      // 11 rows -> stride 1
  Segment r = Rect(0, 40, 70, 0, 60, {100, 100, 100});       // 61 rows -> stride 4 (16 samples)
  ASSERT_EQ(l.sample_stride, 1);
  ASSERT_EQ(r.sample_stride, 4);
  SegmentMatcherOptions o;
  o.max_height_ratio = 10;
  o.max_area_ratio = 10;
  o.min_row_overlap = 0.1;
  PairEvaluation ev = EvaluatePair(l, r, o);
  ASSERT_TRUE(ev.compatible);
  EXPECT_EQ(ev.rows, 3);  // rows 12, 16, 20
  EXPECT_NEAR(ev.disparity, 10.0, 1e-9);
}

TEST(SegmentMatcher, ExactShiftHasZeroEdgeCost) {
  Segment l = Rect(0, 100, 140, 10, 50, {80, 90, 100});
  Segment r = Rect(0, 70, 110, 10, 50, {80, 90, 100});
  SegmentMatcherOptions o;
  PairEvaluation ev = EvaluatePair(l, r, o);
  ASSERT_TRUE(ev.compatible);
  EXPECT_DOUBLE_EQ(ev.disparity, 30.0);
  EXPECT_NEAR(ev.cost, 0.0, 1e-12);
  EXPECT_TRUE(ev.left_edge_used && ev.right_edge_used);
}

TEST(SegmentMatcher, OccludedBoundaryTakesTheSmallerDisparity) {
  // The left boundary of the right-view segment is where a nearer occluder
  // ends (it moved by 25, the segment itself by 10).
  Segment l = Rect(0, 100, 160, 0, 40, {50, 50, 50});
  Segment r = Rect(0, 75, 150, 0, 40, {50, 50, 50});
  SegmentMatcherOptions o;
  PairEvaluation ev = EvaluatePair(l, r, o);
  ASSERT_TRUE(ev.compatible);
  EXPECT_NEAR(ev.disparity, 10.0, 1e-9);
  EXPECT_FALSE(ev.left_edge_used);
  EXPECT_TRUE(ev.right_edge_used);
  EXPECT_NEAR(ev.cost, o.occlusion_penalty + o.w_area * std::log(75.0 / 60.0), 1e-9);
  auto pts = EdgeCorrespondences(l, r, ev);
  ASSERT_EQ(pts.size(), l.edges.size());
  for (const auto& p : pts) {
    EXPECT_DOUBLE_EQ(p.d, 10.0);
    EXPECT_DOUBLE_EQ(p.x, 159.5);
  }
}

TEST(SegmentMatcher, SlantedInYIsNotPenalised) {
  // A ground-plane strip: disparity grows by 0.5 px per row.
  std::vector<Span> ls, rs;
  for (int y = 0; y < 60; ++y) {
    const int d = 10 + y / 2;
    ls.push_back({y, 200, 260});
    rs.push_back({y, 200 - d, 260 - d});
  }
  Segment l = MakeSegment(0, ls, {60, 60, 60});
  Segment r = MakeSegment(0, rs, {60, 60, 60});
  SegmentMatcherOptions o;
  PairEvaluation ev = EvaluatePair(l, r, o);
  ASSERT_TRUE(ev.compatible);
  EXPECT_NEAR(ev.slope_y, 0.5, 0.03);
  EXPECT_NEAR(ev.disparity, 10 + 0.5 * l.cy(), 0.6);
  EXPECT_LT(ev.cost, 0.35);
}

TEST(SegmentMatcher, FiltersRejectIncompatiblePairs) {
  SegmentMatcherOptions o;
  Segment l = Rect(0, 100, 140, 10, 50, {80, 90, 100});
  EXPECT_FALSE(EvaluatePair(l, Rect(0, 70, 110, 10, 50, {180, 190, 200}), o).compatible);  // colour
  EXPECT_FALSE(EvaluatePair(l, Rect(0, 70, 110, 10, 150, {80, 90, 100}), o).compatible);  // height
  EXPECT_FALSE(EvaluatePair(l, Rect(0, 70, 110, 45, 85, {80, 90, 100}), o).compatible);   // overlap
  EXPECT_FALSE(EvaluatePair(l, Rect(0, 90, 300, 10, 50, {80, 90, 100}), o).compatible);   // area
  // Negative disparity is outside the default range [0, inf).
  EXPECT_FALSE(EvaluatePair(l, Rect(0, 110, 150, 10, 50, {80, 90, 100}), o).compatible);
}

// A random "scene": rectangles in the left view, the same rectangles shifted
// by their own disparities in the right view, plus distractors.
void RandomScene(unsigned seed, std::vector<Segment>* left, std::vector<Segment>* right,
                 std::vector<int>* truth_d) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> ux(0, 900), uy(0, 400), uw(8, 60), uh(6, 50), ud(0, 80), uc(20, 230);
  left->clear();
  right->clear();
  truth_d->clear();
  for (int i = 0; i < 60; ++i) {
    const int x = ux(rng) + 100, y = uy(rng), w = uw(rng), h = uh(rng), d = ud(rng);
    std::array<double, 3> col{double(uc(rng)), double(uc(rng)), double(uc(rng))};
    left->push_back(Rect(i, x, x + w, y, y + h, col));
    right->push_back(Rect(i, x - d, x - d + w, y, y + h, col));
    truth_d->push_back(d);
  }
  std::uniform_int_distribution<int> dc(0, 40);
  for (int i = 0; i < 40; ++i) {
    const Segment& src = (*right)[static_cast<std::size_t>(i)];
    std::array<double, 3> col{src.mean(0) + dc(rng) - 20, src.mean(1), src.mean(2)};
    const int shift = uw(rng);
    right->push_back(Rect(60 + i, src.x_min - shift, src.x_max + 1 - shift, src.y0 + 1, src.y1, col));
  }
  std::shuffle(right->begin(), right->end(), rng);
  for (std::size_t i = 0; i < right->size(); ++i) (*right)[i].id = static_cast<std::int32_t>(i);
}

TEST(SegmentMatcher, FastEqualsReferenceOnRandomScenes) {
  for (unsigned seed = 0; seed < 12; ++seed) {
    std::vector<Segment> left, right;
    std::vector<int> truth;
    RandomScene(seed, &left, &right, &truth);
    SegmentMatcherOptions o;
    o.candidates = 1 + static_cast<int>(seed % 6) * 3;
    o.bands = 1 + static_cast<int>(seed % 4) * 20;
    if (seed % 3 == 1) o.max_disparity = 50;
    if (seed % 3 == 2) o.min_disparity = 10;
    auto fast = MatchSegments(left, right, 460, o, 1 + static_cast<int>(seed % 2));
    auto ref = MatchSegmentsReference(left, right, o);
    ASSERT_EQ(fast.size(), ref.size());
    for (std::size_t i = 0; i < fast.size(); ++i) {
      EXPECT_EQ(fast[i].right, ref[i].right) << "seed " << seed << " left " << i;
      EXPECT_EQ(fast[i].cost, ref[i].cost);
      EXPECT_EQ(fast[i].second_cost, ref[i].second_cost);
      EXPECT_EQ(fast[i].evaluated, ref[i].evaluated);
      EXPECT_EQ(fast[i].unique, ref[i].unique);
      EXPECT_EQ(fast[i].mutual, ref[i].mutual);
    }
  }
}

TEST(SegmentMatcher, RecoversTrueDisparitiesWithEnoughCandidates) {
  std::vector<Segment> left, right;
  std::vector<int> truth;
  RandomScene(99, &left, &right, &truth);
  SegmentMatcherOptions o;
  o.candidates = 64;
  MatchStats stats;
  auto m = MatchSegments(left, right, 460, o, 1, &stats);
  int correct = 0;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m[i].right >= 0 && std::abs(m[i].disparity - static_cast<float>(truth[i])) < 0.5f) ++correct;
  EXPECT_GE(correct, 57) << "of 60";
  EXPECT_EQ(stats.left_segments, 60);
  EXPECT_EQ(stats.matchable, 60);
  EXPECT_GE(stats.mutual, 50);
}

TEST(SegmentMatcher, CandidateCountIsInSegmentsNotPixels) {
  // The true match lies 800 px away with 3 compatible segments in between: it
  // is found with 4 hypotheses, and not with 3, whatever the pixel distance.
  std::vector<Segment> left{Rect(0, 2000, 2040, 10, 40, {100, 100, 100})};
  std::vector<Segment> right;
  for (int i = 0; i < 3; ++i) right.push_back(Rect(i, 1900 - 200 * i, 1940 - 200 * i, 10, 40, {104, 100, 100}));
  std::vector<Span> spans;  // the true match, with slightly noisy edges
  right.push_back(Rect(3, 1200, 1240, 10, 40, {100, 100, 100}));
  SegmentMatcherOptions o;
  o.candidates = 4;
  auto m = MatchSegments(left, right, 100, o);
  EXPECT_EQ(m[0].right, 3);
  EXPECT_NEAR(m[0].disparity, 800, 1e-9);
  o.candidates = 3;
  m = MatchSegments(left, right, 100, o);
  EXPECT_NE(m[0].right, 3);
  EXPECT_EQ(m[0].evaluated, 3);
}

TEST(SegmentMatcher, SmallSegmentsAreNotMatched) {
  std::vector<Segment> left{Rect(0, 100, 140, 10, 50, {80, 90, 100})};
  std::vector<Segment> right{Rect(0, 70, 110, 10, 50, {80, 90, 100})};
  left[0].small = true;
  auto m = MatchSegments(left, right, 100, SegmentMatcherOptions{});
  EXPECT_EQ(m[0].right, -1);
  EXPECT_EQ(m[0].evaluated, 0);
}

TEST(SegmentMatcher, ThreadCountDoesNotChangeResults) {
  std::vector<Segment> left, right;
  std::vector<int> truth;
  RandomScene(5, &left, &right, &truth);
  // Replicate to exceed the per-thread minimum block.
  std::vector<Segment> big_l, big_r;
  for (int rep = 0; rep < 10; ++rep) {
    for (Segment s : left) {
      s.id = static_cast<std::int32_t>(big_l.size());
      big_l.push_back(s);
    }
  }
  for (Segment s : right) big_r.push_back(s);
  SegmentMatcherOptions o;
  auto a = MatchSegments(big_l, big_r, 460, o, 1);
  auto b = MatchSegments(big_l, big_r, 460, o, 3);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].right, b[i].right);
    EXPECT_EQ(a[i].cost, b[i].cost);
    EXPECT_EQ(a[i].mutual, b[i].mutual);
  }
}

TEST(SegmentMatcher, BadOptionsAndInputs) {
  SegmentMatcherOptions o;
  o.candidates = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = SegmentMatcherOptions{};
  o.min_disparity = 10;
  o.max_disparity = 5;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = SegmentMatcherOptions{};
  o.uniqueness = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  std::vector<Segment> left{Rect(3, 100, 140, 10, 50, {80, 90, 100})};  // id != index
  EXPECT_THROW(MatchSegments(left, {}, 100, SegmentMatcherOptions{}), InvalidArgument);
  std::vector<Segment> ok{Rect(0, 100, 140, 10, 50, {80, 90, 100})};
  EXPECT_THROW(MatchSegments(ok, {}, 0, SegmentMatcherOptions{}), InvalidArgument);
  EXPECT_NO_THROW(MatchSegments(ok, {}, 100, SegmentMatcherOptions{}, kMaxThreads));
  for (int threads : {0, kMaxThreads + 1}) {
    try {
      MatchSegments(ok, {}, 100, SegmentMatcherOptions{}, threads);
      ADD_FAILURE() << "threads " << threads << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("threads"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace segstereo
