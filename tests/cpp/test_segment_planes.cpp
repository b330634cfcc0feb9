#include <gtest/gtest.h>

#include <cmath>

#include "segment_builder.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/plane_smoothing.hpp"
#include "segstereo/segment_planes.hpp"

namespace segstereo {
namespace {

// Sampled rows where segment 1 spans x in [x0, x1) on rows y = 0, 4, ..., and
// segments 0 and 2 are its left and right neighbours; all boundaries matched
// with the disparity of `plane` at the boundary (so both ends of run 1 agree).
void PlaneRows(const Plane& plane, int x0, int x1, std::vector<SampledRow>* rows,
               std::vector<std::vector<EdgeMatch>>* matches) {
  rows->clear();
  matches->clear();
  for (int y = 0; y < 40; y += 4) {
    SampledRow r;
    r.y = y;
    const float b0 = static_cast<float>(x0) - 0.5f, b1 = static_cast<float>(x1) - 0.5f;
    // push_back, not an initializer list: GCC 12 warns falsely (-Wnonnull) on the latter.
    r.runs.push_back({0, x0, -0.5f, b0, {10, 10, 10}, 0, 0});
    r.runs.push_back({x0, x1, b0, b1, {200, 200, 200}, 1, 0});
    r.runs.push_back({x1, 300, b1, 299.5f, {10, 10, 10}, 2, 0});
    rows->push_back(r);
    matches->push_back({{0, 0, static_cast<float>(plane(b0, y)), 0.f}, {1, 1, static_cast<float>(plane(b1, y)), 0.f}});
  }
}

TEST(SegmentPlanes, RecoversTheSlantedPlaneOfARun) {
  Plane truth;
  truth.valid = true;
  truth.a = 0.05;
  truth.b = -0.1;
  truth.c = 30;
  std::vector<SampledRow> rows;
  std::vector<std::vector<EdgeMatch>> m;
  PlaneRows(truth, 100, 160, &rows, &m);
  SegmentPlaneOptions o;
  o.contrast_scale = 0;
  SegmentPlanes sp = FitSegmentPlanes(rows, m, 3, o, PlaneFitOptions{});
  ASSERT_TRUE(sp.planes[1].valid);
  EXPECT_TRUE(sp.reliable[1]);
  EXPECT_NEAR(sp.planes[1].a, truth.a, 1e-4);
  EXPECT_NEAR(sp.planes[1].b, truth.b, 1e-4);
  EXPECT_NEAR(sp.planes[1].c, truth.c, 1e-2);
  EXPECT_EQ(sp.points[1], 20);
  // The neighbours got one boundary each per row, unconfirmed.
  EXPECT_EQ(sp.points[0], 10);
  EXPECT_EQ(sp.point_begin.back(), sp.point_data.size());
}

TEST(SegmentPlanes, AnOccludedBoundaryGivesItsFartherSide) {
  // Run 1's left boundary moved with a nearer occluder (d 25), its right one
  // is its own (d 10): only the smaller is its point.
  std::vector<SampledRow> rows;
  std::vector<std::vector<EdgeMatch>> m;
  Plane flat;
  flat.valid = true;
  flat.c = 10;
  PlaneRows(flat, 100, 160, &rows, &m);
  for (auto& r : m) r[0].disparity = 25;
  SegmentPlaneOptions o;
  o.contrast_scale = 0;
  SegmentPlanes sp = FitSegmentPlanes(rows, m, 3, o, PlaneFitOptions{});
  EXPECT_EQ(sp.points[1], 10);
  EXPECT_NEAR(sp.planes[1].c, 10, 1e-9);
  for (std::size_t k = sp.point_begin[1]; k < sp.point_begin[2]; ++k) EXPECT_DOUBLE_EQ(sp.point_data[k].weight, o.single_weight);
}

TEST(SegmentPlanes, MergedTextureRunsCollectNothing) {
  std::vector<SampledRow> rows;
  std::vector<std::vector<EdgeMatch>> m;
  Plane flat;
  flat.valid = true;
  flat.c = 12;
  PlaneRows(flat, 100, 160, &rows, &m);
  for (auto& r : rows) r.runs[1].segment = -1;
  SegmentPlanes sp = FitSegmentPlanes(rows, m, 3, SegmentPlaneOptions{}, PlaneFitOptions{});
  EXPECT_EQ(sp.points[1], 0);
  EXPECT_FALSE(sp.planes[1].valid);
}

TEST(SegmentPlanes, ReliabilityNeedsSupport) {
  std::vector<SampledRow> rows;
  std::vector<std::vector<EdgeMatch>> m;
  Plane flat;
  flat.valid = true;
  flat.c = 5;
  PlaneRows(flat, 100, 160, &rows, &m);
  rows.resize(1);
  m.resize(1);
  SegmentPlaneOptions o;
  o.min_inliers = 3;
  SegmentPlanes sp = FitSegmentPlanes(rows, m, 3, o, PlaneFitOptions{});
  EXPECT_TRUE(sp.planes[1].valid);
  EXPECT_FALSE(sp.reliable[1]);  // 2 points < 3
  EXPECT_THROW(FitSegmentPlanes(rows, m, 1, o, PlaneFitOptions{}), InvalidArgument);  // id 2 out of range
  m.clear();
  EXPECT_THROW(FitSegmentPlanes(rows, m, 3, o, PlaneFitOptions{}), InvalidArgument);
}

TEST(PlaneSmoothing, PoolsAgreeingNeighboursAndNotAcrossDepthEdges) {
  // Four units in a row: 0-1-2 on one plane (d = 20), 3 on another (d = 26).
  // Each has 6 noisy points; smoothing pools 0-1-2 but leaves 3 alone.
  std::vector<Segment> units;
  for (int i = 0; i < 4; ++i) {
    units.push_back(testing::Rect(i, 20 * i, 20 * i + 20, 0, 19, {50, 50, 50}));
    if (i) units.back().earlier_neighbours = {i - 1};
  }
  SegmentGraph graph(units, SegmentGraphOptions{});
  SegmentPlanes support;
  support.point_begin = {0};
  const double noise[6] = {0.4, -0.3, 0.25, -0.35, 0.3, -0.2};
  const double bias[4] = {0.3, -0.25, 0.2, 0.0};
  for (int i = 0; i < 4; ++i) {
    const double d = i < 3 ? 20.0 : 26.0;
    for (int k = 0; k < 6; ++k)
      support.point_data.push_back({20.0 * i + 3 * k, 2.0 + 3 * k, d + bias[i] + noise[k], 1.0});
    support.point_begin.push_back(support.point_data.size());
  }
  std::vector<Plane> planes(4);
  for (int i = 0; i < 4; ++i) {
    planes[static_cast<std::size_t>(i)].valid = true;
    planes[static_cast<std::size_t>(i)].c = (i < 3 ? 20.0 : 26.0) + bias[i];
  }
  PlaneFitOptions po;
  po.min_points_slanted = 1000;  // keep the fits fronto-parallel
  PlaneSmoothingOptions so;
  so.passes = 1;
  so.neighbour_weight = 1.0;
  std::vector<Plane> out = planes;
  SmoothPlanes(units, graph, support, so, po, &out);
  // Unit 1 sees 0 and 2: its offset shrinks towards the pooled mean.
  EXPECT_LT(std::abs(out[1].c - 20.0), std::abs(planes[1].c - 20.0));
  EXPECT_NEAR(out[3].c, planes[3].c, 1e-12);  // untouched: its neighbour disagrees
  SmoothPlanes(units, graph, support, PlaneSmoothingOptions{0, 1.0, 0.5}, po, &planes);  // passes 0: no change
  EXPECT_DOUBLE_EQ(planes[1].c, 20.0 - 0.25);
  PlaneSmoothingOptions bad;
  bad.agreement = 0;
  EXPECT_THROW(bad.Check(), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
