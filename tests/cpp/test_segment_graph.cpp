#include <gtest/gtest.h>

#include <random>

#include "segment_builder.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/segment_graph.hpp"

namespace segstereo {
namespace {

using testing::Rect;

Plane Fronto(double d) {
  Plane p;
  p.valid = true;
  p.c = d;
  return p;
}

// A chain 0 - 1 - 2 - 3 (each lists its predecessor as an earlier neighbour).
std::vector<Segment> Chain(const std::vector<double>& grey) {
  std::vector<Segment> segs;
  for (std::size_t i = 0; i < grey.size(); ++i) {
    segs.push_back(Rect(static_cast<std::int32_t>(i), 10 * static_cast<int>(i), 10 * static_cast<int>(i) + 10, 0, 5,
                        {grey[i], grey[i], grey[i]}));
    if (i) segs.back().earlier_neighbours = {static_cast<std::int32_t>(i - 1)};
  }
  return segs;
}

TEST(SegmentGraph, SymmetricAdjacencyAndWeights) {
  auto segs = Chain({10, 20, 20, 50});
  SegmentGraphOptions o;
  SegmentGraph g(segs, o);
  EXPECT_EQ(g.vertex_count(), 4);
  EXPECT_EQ(g.edge_count(), 3);
  EXPECT_EQ(g.Neighbours(1), (std::vector<std::int32_t>{0, 2}));
  EXPECT_EQ(g.Neighbours(0), (std::vector<std::int32_t>{1}));
  EXPECT_DOUBLE_EQ(g.Weight(0, 1), o.step_cost + 10.0);
  EXPECT_DOUBLE_EQ(g.Weight(1, 0), g.Weight(0, 1));
  EXPECT_DOUBLE_EQ(g.Weight(1, 2), o.step_cost);
  EXPECT_TRUE(std::isinf(g.Weight(0, 3)));
}

TEST(SegmentGraph, FillTakesTheColourNearestReliablePlane) {
  auto segs = Chain({10, 12, 40, 45});
  std::vector<Plane> planes{Fronto(5), Plane{}, Plane{}, Fronto(30)};
  std::vector<bool> reliable{true, false, false, true};
  SegmentGraphOptions o;
  SegmentGraph g(segs, o);
  FillResult f = FillPlanes(g, segs, planes, reliable, o);
  EXPECT_EQ(f.source, (std::vector<std::int32_t>{0, 0, 3, 3}));
  EXPECT_DOUBLE_EQ(f.planes[1].c, 5);
  EXPECT_DOUBLE_EQ(f.planes[2].c, 30);
  EXPECT_DOUBLE_EQ(f.cost[1], o.step_cost + 2);
  EXPECT_DOUBLE_EQ(f.cost[0], 0);
}

TEST(SegmentGraph, BackgroundBiasPrefersTheFartherSurface) {
  // Segment 1 sits between a near (d=40) and a far (d=10) reliable segment of
  // equal colour distance: without bias the lower id wins the tie, with bias
  // the far one wins.
  auto segs = Chain({20, 20, 20});
  std::vector<Plane> planes{Fronto(40), Plane{}, Fronto(10)};
  std::vector<bool> reliable{true, false, true};
  SegmentGraphOptions o;
  SegmentGraph g(segs, o);
  EXPECT_EQ(FillPlanes(g, segs, planes, reliable, o).source[1], 0);
  o.background_bias = 0.1;
  SegmentGraph g2(segs, o);
  FillResult f = FillPlanes(g2, segs, planes, reliable, o);
  EXPECT_EQ(f.source[1], 2);
  EXPECT_EQ(f.source[0], 0);  // reliable segments keep their own plane
}

TEST(SegmentGraph, MaxFillCostLeavesFarSegmentsEmpty) {
  auto segs = Chain({10, 10, 100});
  std::vector<Plane> planes{Fronto(5), Plane{}, Plane{}};
  std::vector<bool> reliable{true, false, false};
  SegmentGraphOptions o;
  o.max_fill_cost = 10;
  SegmentGraph g(segs, o);
  FillResult f = FillPlanes(g, segs, planes, reliable, o);
  EXPECT_EQ(f.source[1], 0);
  EXPECT_EQ(f.source[2], -1);
  EXPECT_FALSE(f.planes[2].valid);
  EXPECT_TRUE(std::isinf(f.cost[2]));
}

TEST(SegmentGraph, FastEqualsReferenceOnRandomGraphs) {
  for (unsigned seed = 0; seed < 15; ++seed) {
    std::mt19937 rng(seed);
    const int n = 5 + static_cast<int>(seed) * 7;
    std::uniform_int_distribution<int> grey(0, 255), coin(0, 3);
    std::vector<Segment> segs;
    std::vector<Plane> planes(static_cast<std::size_t>(n));
    std::vector<bool> reliable(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double gv = grey(rng);
      segs.push_back(Rect(i, i, i + 1, 0, 0, {gv, gv, gv}));
      for (int j = 0; j < i; ++j)
        if (std::uniform_int_distribution<int>(0, n)(rng) < 3) segs.back().earlier_neighbours.push_back(j);
      reliable[static_cast<std::size_t>(i)] = coin(rng) == 0;
      if (reliable[static_cast<std::size_t>(i)] || coin(rng) == 0) planes[static_cast<std::size_t>(i)] = Fronto(grey(rng) / 4.0);
    }
    SegmentGraphOptions o;
    o.background_bias = (seed % 3) * 0.05;
    o.max_fill_cost = seed % 2 ? 80.0 : std::numeric_limits<double>::infinity();
    SegmentGraph g(segs, o);
    FillResult a = FillPlanes(g, segs, planes, reliable, o);
    FillResult b = FillPlanesReference(segs, planes, reliable, o);
    EXPECT_EQ(a.source, b.source) << seed;
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(a.planes[static_cast<std::size_t>(i)].valid, b.planes[static_cast<std::size_t>(i)].valid);
      if (std::isfinite(a.cost[static_cast<std::size_t>(i)])) {
        EXPECT_NEAR(a.cost[static_cast<std::size_t>(i)], b.cost[static_cast<std::size_t>(i)], 1e-9);
      }
    }
  }
}

TEST(SegmentGraph, BadInputs) {
  auto segs = Chain({1, 2});
  segs[1].earlier_neighbours = {1};  // not earlier
  EXPECT_THROW(SegmentGraph(segs, SegmentGraphOptions{}), InvalidArgument);
  auto ok = Chain({1, 2});
  SegmentGraph g(ok, SegmentGraphOptions{});
  EXPECT_THROW(FillPlanes(g, ok, {Plane{}}, {true, false}, SegmentGraphOptions{}), InvalidArgument);
  SegmentGraphOptions o;
  o.step_cost = 0;
  o.colour_weight = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
