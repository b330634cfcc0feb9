#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "segstereo/errors.hpp"
#include "segstereo/plane_fit.hpp"

namespace segstereo {
namespace {

std::vector<DisparityPoint> PlanePoints(double a, double b, double c, int n, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, 200), uy(0, 100);
  std::normal_distribution<double> nd(0, noise);
  std::vector<DisparityPoint> pts;
  for (int i = 0; i < n; ++i) {
    const double x = ux(rng), y = uy(rng);
    pts.push_back({x, y, a * x + b * y + c + (noise > 0 ? nd(rng) : 0.0), 1.0});
  }
  return pts;
}

TEST(PlaneFit, RecoversExactPlane) {
  PlaneFitOptions o;
  auto pts = PlanePoints(0.05, -0.1, 30, 60, 0, 1);
  Plane p = FitPlane(pts, o);
  ASSERT_TRUE(p.valid);
  EXPECT_FALSE(p.fronto);
  EXPECT_NEAR(p.a, 0.05, 1e-9);
  EXPECT_NEAR(p.b, -0.1, 1e-9);
  EXPECT_NEAR(p.c, 30, 1e-7);
  EXPECT_EQ(p.inliers, 60);
}

TEST(PlaneFit, MatchesLeastSquaresReferenceWithoutOutliers) {
  PlaneFitOptions o;
  o.inlier_threshold = 5.0;  // noise well inside the quadratic zone of Huber
  for (unsigned seed = 0; seed < 20; ++seed) {
    auto pts = PlanePoints(0.02 * (seed % 5), -0.01 * (seed % 7), 10 + seed, 40, 0.3, seed);
    Plane a = FitPlane(pts, o), r = FitPlaneLeastSquaresReference(pts);
    ASSERT_TRUE(a.valid && r.valid);
    EXPECT_NEAR(a.a, r.a, 1e-6) << seed;
    EXPECT_NEAR(a.b, r.b, 1e-6) << seed;
    EXPECT_NEAR(a.c, r.c, 1e-4) << seed;
  }
}

TEST(PlaneFit, RejectsOutliersThatBreakLeastSquares) {
  PlaneFitOptions o;
  auto pts = PlanePoints(0.03, 0.02, 20, 80, 0.1, 7);
  for (int i = 0; i < 20; ++i) pts[static_cast<std::size_t>(i)].d += 25;  // an occluder's edges: 20% outliers
  Plane robust = FitPlane(pts, o), ls = FitPlaneLeastSquaresReference(pts);
  EXPECT_NEAR(robust.c + robust.a * 100 + robust.b * 50, 20 + 0.03 * 100 + 0.02 * 50, 0.15);
  EXPECT_GT(std::abs(ls.c + ls.a * 100 + ls.b * 50 - (20 + 3 + 1)), 2.0);  // LS is pulled away
  EXPECT_GE(robust.inliers, 55);
  EXPECT_LE(robust.inliers, 62);
}

TEST(PlaneFit, FrontoParallelWhenExtentTooSmall) {
  PlaneFitOptions o;
  std::vector<DisparityPoint> pts;
  for (int i = 0; i < 20; ++i) pts.push_back({100.0 + 0.1 * i, 50.0 + 0.1 * i, 12.0 + 0.01 * i, 1.0});
  Plane p = FitPlane(pts, o);
  ASSERT_TRUE(p.valid);
  EXPECT_TRUE(p.fronto);
  EXPECT_EQ(p.a, 0.0);
  EXPECT_EQ(p.b, 0.0);
  EXPECT_NEAR(p.c, 12.095, 0.01);
}

TEST(PlaneFit, SlopeLimitFallsBackToFronto) {
  PlaneFitOptions o;
  o.max_slope = 0.2;
  auto pts = PlanePoints(0.6, 0, 10, 50, 0, 3);
  Plane p = FitPlane(pts, o);
  EXPECT_TRUE(p.fronto);
  EXPECT_EQ(p.a, 0.0);
}

TEST(PlaneFit, InitialEstimateSurvivesStrongSlant) {
  // A ground plane: disparity changes by 40 px over the points; the median
  // start with a 3-threshold cut would drop most of them.
  PlaneFitOptions o;
  auto pts = PlanePoints(0, 0.4, 5, 60, 0.05, 11);
  Plane init;
  init.valid = true;
  init.b = 0.38;
  init.c = 6;
  Plane p = FitPlane(pts, o, &init);
  EXPECT_NEAR(p.b, 0.4, 0.01);
  EXPECT_NEAR(p.c, 5, 0.5);
}

TEST(PlaneFit, EmptyIsInvalidAndOptionsChecked) {
  EXPECT_FALSE(FitPlane({}, PlaneFitOptions{}).valid);
  PlaneFitOptions o;
  o.inlier_threshold = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = PlaneFitOptions{};
  o.max_slope = 1.5;
  EXPECT_THROW(o.Check(), InvalidArgument);
  o = PlaneFitOptions{};
  o.min_points_slanted = 2;
  EXPECT_THROW(o.Check(), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
