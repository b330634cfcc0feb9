#include <gtest/gtest.h>
#include <algorithm>
#include <random>
#include <limits>
#include <cstring>

#include <cmath>

#include "segment_builder.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/rasterizer.hpp"
#include "segstereo/segmenter.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

using testing::ExpectThrowWith;
using testing::MakeSegment;

TEST(Rasterizer, PaintsPlanesAtPixelCentresAndInfElsewhere) {
  // An L-shaped segment and a second one; pixel (0,0) belongs to none.
  std::vector<Segment> segs{
      MakeSegment(0, {{0, 1, 5}, {1, 1, 2}, {2, 1, 2}}, {1, 1, 1}),
      MakeSegment(1, {{1, 2, 5}, {2, 2, 5}}, {1, 1, 1}),
  };
  Plane p0;
  p0.valid = true;
  p0.a = 0.5;
  p0.b = 0.25;
  p0.c = 3;
  Plane p1;  // invalid: stays +inf
  RasterOptions o;
  DisparityImage d = PaintDisparity(segs, {p0, p1}, 5, 3, o);
  EXPECT_TRUE(std::isinf(d.at(0, 0)));
  EXPECT_FLOAT_EQ(d.at(4, 0), 5.0f);
  EXPECT_FLOAT_EQ(d.at(1, 2), 4.0f);
  EXPECT_TRUE(std::isinf(d.at(3, 1)));
  LabelImage labels = PaintLabels(segs, 5, 3);
  EXPECT_EQ(labels.at(0, 0), -1);
  EXPECT_EQ(labels.at(1, 1), 0);
  EXPECT_EQ(labels.at(4, 2), 1);
  // Every painted pixel equals its segment's plane at that pixel.
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      if (labels.at(x, y) == 0) {
        EXPECT_FLOAT_EQ(d.at(x, y), static_cast<float>(p0(x, y)));
      }
    }
}

TEST(Rasterizer, ClampsToTheSearchRange) {
  std::vector<Segment> segs{MakeSegment(0, {{0, 0, 10}}, {1, 1, 1})};
  Plane p;
  p.valid = true;
  p.a = 2;
  p.c = -4;
  RasterOptions o;
  o.max_disparity = 10;
  DisparityImage d = PaintDisparity(segs, {p}, 10, 1, o);
  EXPECT_FLOAT_EQ(d.at(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(d.at(3, 0), 2.0f);
  EXPECT_FLOAT_EQ(d.at(9, 0), 10.0f);
}

// Painting each entry with planes[plane_of[i]] (the matcher's groups) is
// painting with the planes expanded per entry, at any thread count; a
// plane_of that does not fit is refused before anything is painted.
TEST(Rasterizer, PlaneIndexPaintsTheExpandedPlanes) {
  std::vector<Segment> segs;
  for (int i = 0; i < 30; ++i) {
    std::vector<Span> spans;
    for (int y = i % 5; y < 19; y += 1 + i % 4) spans.push_back({y, (i * 7) % 23, (i * 7) % 23 + 2 + i % 6});
    segs.push_back(MakeSegment(i, spans, {1, 1, 1}));
  }
  std::vector<Plane> groups(6);
  for (int g = 0; g < 6; ++g) {
    groups[static_cast<std::size_t>(g)].valid = g != 4;  // one group without a plane
    groups[static_cast<std::size_t>(g)].a = 0.2 * g - 0.3;
    groups[static_cast<std::size_t>(g)].b = 0.07 * g;
    groups[static_cast<std::size_t>(g)].c = 1.5 + g;
  }
  std::vector<std::int32_t> plane_of(segs.size());
  std::vector<Plane> expanded(segs.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    plane_of[i] = static_cast<std::int32_t>((i * 5) % 6);
    expanded[i] = groups[static_cast<std::size_t>(plane_of[i])];
  }
  const SpanTable table = MakeSpanTable(segs);
  RasterOptions o;
  o.max_disparity = 5.0;  // some values clamped
  const DisparityImage ref = PaintDisparity(table, expanded, 31, 19, o, 1);
  int painted = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) painted += std::isfinite(ref.data()[k]) ? 1 : 0;
  EXPECT_GT(painted, 100);
  for (int threads : {1, 2, 5}) {
    DisparityImage d;
    PaintDisparity(table, plane_of, groups, 31, 19, o, threads, &d);
    ASSERT_EQ(d.width(), 31);
    ASSERT_EQ(d.height(), 19);
    for (std::size_t k = 0; k < d.size(); ++k) {
      const float a = ref.data()[k], b = d.data()[k];
      ASSERT_TRUE(a == b || (std::isinf(a) && std::isinf(b))) << threads << " at " << k;
    }
  }
  DisparityImage untouched(3, 2, 1, 7.0f);
  std::vector<std::int32_t> bad = plane_of;
  bad[7] = 6;
  ExpectThrowWith<InvalidArgument>([&] { PaintDisparity(table, bad, groups, 31, 19, o, 1, &untouched); },
                                   {"plane_of[7] = 6"});
  bad[7] = -1;
  EXPECT_THROW(PaintDisparity(table, bad, groups, 31, 19, o, 1, &untouched), InvalidArgument);
  bad.pop_back();
  ExpectThrowWith<InvalidArgument>([&] { PaintDisparity(table, bad, groups, 31, 19, o, 1, &untouched); },
                                   {"plane_of"});
  EXPECT_EQ(untouched.width(), 3);
  EXPECT_EQ(untouched.at(2, 1), 7.0f);
}

// Painting in bands of rows on several threads gives the one-thread image
// bit for bit, also where segments overlap (the later one wins), and a bad
// span throws from any thread.
TEST(Rasterizer, ThreadsPaintTheOneThreadImage) {
  std::vector<Segment> segs;
  std::vector<Plane> planes;
  for (int i = 0; i < 40; ++i) {
    std::vector<Span> spans;
    for (int y = i % 7; y < 23; y += 1 + i % 3) spans.push_back({y, (i * 5) % 17, (i * 5) % 17 + 3 + i % 9});
    segs.push_back(MakeSegment(i, spans, {1, 1, 1}));
    Plane p;
    p.valid = i % 5 != 0;
    p.a = 0.1 * (i % 4);
    p.b = -0.05 * (i % 3);
    p.c = 2.0 + i;
    planes.push_back(p);
  }
  RasterOptions o;
  const DisparityImage one = PaintDisparity(segs, planes, 30, 23, o, 1);
  for (int threads : {2, 3, 8, 64}) {
    const DisparityImage many = PaintDisparity(segs, planes, 30, 23, o, threads);
    for (int y = 0; y < 23; ++y)
      for (int x = 0; x < 30; ++x) {
        const float a = one.at(x, y), b = many.at(x, y);
        ASSERT_TRUE(a == b || (std::isinf(a) && std::isinf(b))) << threads << " at " << x << "," << y;
      }
  }
  segs.push_back(MakeSegment(40, {{22, 0, 31}}, {1, 1, 1}));  // x1 beyond the width
  planes.push_back(planes[1]);
  EXPECT_THROW(PaintDisparity(segs, planes, 30, 23, o, 2), InvalidArgument);
  EXPECT_THROW(PaintDisparity(segs, planes, 30, 23, o, 0), InvalidArgument);
  segs.pop_back();
  planes.pop_back();
  // A malformed table is refused, not read out of bounds.
  {
    SpanTable bad = MakeSpanTable(segs);
    bad.offset.back() += 1;
    EXPECT_THROW(PaintDisparity(bad, std::vector<Plane>(bad.size()), 30, 23, o), InvalidArgument);
    bad = MakeSpanTable(segs);
    std::swap(bad.offset[3], bad.offset[4]);
    EXPECT_THROW(PaintSegmentValues(bad, std::vector<float>(bad.size()), 30, 23, 0.f), InvalidArgument);
    bad = MakeSpanTable(segs);
    bad.y1.pop_back();
    EXPECT_THROW(bad.Check(), InvalidArgument);
    bad = MakeSpanTable(segs);  // a painted span below the image: refused with any thread count
    ASSERT_TRUE(planes.back().valid);
    bad.spans.back().y = 23;
    bad.y1.back() = 23;
    for (int threads : {1, 2})
      EXPECT_THROW(PaintDisparity(bad, planes, 30, 23, o, threads), InvalidArgument) << threads;
    // Thread counts outside [1, kMaxThreads].
    for (int threads : {0, kMaxThreads + 1})
      EXPECT_THROW(PaintDisparity(MakeSpanTable(segs), planes, 30, 23, o, threads), InvalidArgument) << threads;
    EXPECT_NO_THROW(SpanTable{}.Check());
  }
  // The span table paints what the segments paint.
  const SpanTable table = MakeSpanTable(segs);
  ASSERT_EQ(table.size(), segs.size());
  const DisparityImage from_table = PaintDisparity(table, planes, 30, 23, o, 2);
  for (int y = 0; y < 23; ++y)
    for (int x = 0; x < 30; ++x) {
      const float a = one.at(x, y), b = from_table.at(x, y);
      ASSERT_TRUE(a == b || (std::isinf(a) && std::isinf(b))) << x << "," << y;
    }
}

// The definition: +inf everywhere, then every valid segment's spans in id
// order (later ones win where they overlap).
DisparityImage ReferencePaint(const SpanTable& t, const std::vector<Plane>& planes, int w, int h, double lo,
                              double hi) {
  DisparityImage out(w, h, 1, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!planes[i].valid) continue;
    for (const Span* s = t.begin(i); s != t.end(i); ++s)
      for (int x = s->x0; x < s->x1; ++x)
        out.at(x, s->y) = static_cast<float>(std::clamp(planes[i].a * x + (planes[i].b * s->y + planes[i].c), lo, hi));
  }
  return out;
}

// Random tables with gaps, overlaps, rows without spans, an entry without
// spans and invalid planes, on wide, tall and small images, spans in row
// order or not, any thread count: always the definition's image, bit for bit.
TEST(Rasterizer, EqualsTheDefinitionOnRandomTables) {
  std::mt19937 rng(21);
  const int sizes[][2] = {{30, 23}, {3000, 47}, {9000, 13}, {40000, 5}, {7, 300}};
  for (auto [w, h] : sizes) {
    for (bool row_order : {true, false}) {
      std::vector<Segment> segs;
      std::vector<Plane> planes;
      std::uniform_int_distribution<int> ux(0, w - 1), uy(0, h - 1), ulen(1, std::max(1, w / 6));
      for (int i = 0; i < 60; ++i) {
        std::vector<Span> spans;
        const int ya = uy(rng), yb = std::min(h - 1, ya + uy(rng) / 2);
        for (int y = ya; y <= yb; y += 1 + static_cast<int>(rng() % 3)) {
          const int x0 = ux(rng), x1 = std::min(w, x0 + ulen(rng));
          spans.push_back({y, x0, x1});
          if (rng() % 4 == 0) {  // a second span on the row
            const int x2 = ux(rng);
            spans.push_back({y, x2, std::min(w, x2 + 1 + static_cast<int>(rng() % 5))});
          }
        }
        if (!row_order && spans.size() > 2) std::reverse(spans.begin(), spans.end());
        segs.push_back(MakeSegment(i, spans, {1, 1, 1}));
        Plane p;
        p.valid = rng() % 6 != 0;
        p.a = (static_cast<int>(rng() % 21) - 10) * 0.013;
        p.b = (static_cast<int>(rng() % 21) - 10) * 0.021;
        p.c = static_cast<double>(rng() % 50) - 5.0;  // some below the clamp
        planes.push_back(p);
      }
      SpanTable table = MakeSpanTable(segs);
      table.offset.push_back(table.offset.back());  // an entry without spans
      table.y0.push_back(1);
      table.y1.push_back(0);
      planes.push_back(planes[1]);
      RasterOptions o;
      o.min_disparity = 0.5;
      o.max_disparity = 30.25;
      const DisparityImage want = ReferencePaint(table, planes, w, h, o.min_disparity, o.max_disparity);
      for (int threads : {1, 2, 3, 8}) {
        const DisparityImage got = PaintDisparity(table, planes, w, h, o, threads);
        ASSERT_EQ(got.width(), w);
        ASSERT_EQ(got.height(), h);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) {
            const float a = want.at(x, y), b = got.at(x, y);
            ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0)
                << w << "x" << h << (row_order ? " in row order" : " unordered") << " threads " << threads << " at "
                << x << "," << y << ": " << a << " vs " << b;
          }
      }
    }
  }
}

TEST(Rasterizer, ValuesAndErrors) {
  std::vector<Segment> segs{MakeSegment(0, {{0, 0, 2}}, {1, 1, 1})};
  Image<float> v = PaintSegmentValues(segs, {0.5f}, 3, 1, -1.0f);
  EXPECT_FLOAT_EQ(v.at(1, 0), 0.5f);
  EXPECT_FLOAT_EQ(v.at(2, 0), -1.0f);
  EXPECT_THROW(PaintSegmentValues(segs, {}, 3, 1, 0.f), InvalidArgument);
  EXPECT_THROW(PaintLabels(segs, 1, 1), InvalidArgument);  // span outside the image
  RasterOptions bad;
  bad.min_disparity = 5;
  bad.max_disparity = 1;
  EXPECT_THROW(bad.Check(), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
