#include <gtest/gtest.h>

#include <cmath>

#include "segment_builder.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/rasterizer.hpp"
#include "segstereo/segmenter.hpp"

namespace segstereo {
namespace {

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
