#include "segstereo/plane_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "segstereo/errors.hpp"

namespace segstereo {

void PlaneFitOptions::Check() const {
  if (!(inlier_threshold > 0))
    throw InvalidArgument("PlaneFitOptions.inlier_threshold must be > 0, got " + std::to_string(inlier_threshold));
  if (iterations < 0)
    throw InvalidArgument("PlaneFitOptions.iterations must be >= 0, got " + std::to_string(iterations));
  if (min_points_slanted < 3)
    throw InvalidArgument("PlaneFitOptions.min_points_slanted must be >= 3, got " +
                          std::to_string(min_points_slanted));
  if (!(min_extent_x >= 0) || !(min_extent_y >= 0))
    throw InvalidArgument("PlaneFitOptions.min_extent_x/min_extent_y must be >= 0");
  if (!(max_slope > 0 && max_slope < 1))
    throw InvalidArgument("PlaneFitOptions.max_slope must be in (0, 1), got " + std::to_string(max_slope));
}

namespace {

double WeightedMedian(std::vector<std::pair<double, double>>& vw) {
  std::sort(vw.begin(), vw.end());
  double total = 0;
  for (const auto& p : vw) total += p.second;
  double acc = 0;
  for (const auto& p : vw) {
    acc += p.second;
    if (acc >= 0.5 * total) return p.first;
  }
  return vw.back().first;
}

// Weighted least squares for the free parameters (slant in x and/or y, and
// the offset); the fixed slopes stay 0. Coordinates are centred for conditioning.
bool SolveWeighted(const std::vector<DisparityPoint>& pts, const std::vector<double>& w, bool fit_x, bool fit_y,
                   double mx, double my, double* a, double* b, double* c) {
  const int n = 1 + (fit_x ? 1 : 0) + (fit_y ? 1 : 0);
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  double wsum = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (w[i] <= 0) continue;
    Eigen::Vector3d row;
    int k = 0;
    row(k++) = 1.0;
    if (fit_x) row(k++) = pts[i].x - mx;
    if (fit_y) row(k++) = pts[i].y - my;
    ata.topLeftCorner(n, n) += w[i] * row.head(n) * row.head(n).transpose();
    atb.head(n) += w[i] * pts[i].d * row.head(n);
    wsum += w[i];
  }
  if (wsum <= 0) return false;
  Eigen::VectorXd sol = ata.topLeftCorner(n, n).ldlt().solve(atb.head(n));
  if (!sol.allFinite()) return false;
  int k = 0;
  const double c0 = sol(k++);
  *a = fit_x ? sol(k++) : 0.0;
  *b = fit_y ? sol(k++) : 0.0;
  *c = c0 - *a * mx - *b * my;
  return true;
}

}  // namespace

Plane FitPlane(const std::vector<DisparityPoint>& points, const PlaneFitOptions& options, const Plane* initial) {
  Plane plane;
  if (points.empty()) return plane;
  // Robust start: weighted median, fronto-parallel.
  std::vector<std::pair<double, double>> vw;
  vw.reserve(points.size());
  double xmin = points[0].x, xmax = xmin, ymin = points[0].y, ymax = ymin;
  double wx = 0, wy = 0, ws = 0;
  for (const auto& p : points) {
    vw.emplace_back(p.d, p.weight);
    xmin = std::min(xmin, p.x);
    xmax = std::max(xmax, p.x);
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
    wx += p.weight * p.x;
    wy += p.weight * p.y;
    ws += p.weight;
  }
  const double mx = wx / ws, my = wy / ws;
  const double c_median = WeightedMedian(vw);
  double a = 0, b = 0, c = c_median;
  const double t = options.inlier_threshold;

  auto count_inliers = [&](bool fit_x, bool fit_y, double* a_out, double* b_out, double* c_out) {
    double pa = 0, pb = 0, pc = c_median;
    if (initial && initial->valid) {
      // Start from the caller's estimate (e.g. a robust line through the
      // edge disparities), which survives strong slants the median does not.
      pa = fit_x ? initial->a : 0.0;
      pb = fit_y ? initial->b : 0.0;
      pc = initial->c + (fit_x ? 0.0 : initial->a * mx) + (fit_y ? 0.0 : initial->b * my);
    }
    std::vector<double> w(points.size());
    for (int it = 0; it <= options.iterations; ++it) {
      // Huber weights around the current estimate (the median at first), with
      // points beyond 3 thresholds dropped.
      for (std::size_t i = 0; i < points.size(); ++i) {
        const double r = std::abs(points[i].d - (pa * points[i].x + pb * points[i].y + pc));
        w[i] = r > 3 * t ? 0.0 : points[i].weight * (r <= t ? 1.0 : t / r);
      }
      double na, nb, nc;
      if (!SolveWeighted(points, w, fit_x, fit_y, mx, my, &na, &nb, &nc)) break;
      pa = na;
      pb = nb;
      pc = nc;
    }
    *a_out = pa;
    *b_out = pb;
    *c_out = pc;
  };

  // Decide which slants the support allows.
  int near_median = 0;
  for (const auto& p : points) {
    const double start = (initial && initial->valid) ? (*initial)(p.x, p.y) : c_median;
    if (std::abs(p.d - start) <= 3 * t) ++near_median;
  }
  bool fit_x = near_median >= options.min_points_slanted && (xmax - xmin) >= options.min_extent_x;
  bool fit_y = near_median >= options.min_points_slanted && (ymax - ymin) >= options.min_extent_y;
  count_inliers(fit_x, fit_y, &a, &b, &c);
  if (std::abs(a) > options.max_slope || std::abs(b) > options.max_slope) {
    fit_x = fit_y = false;
    count_inliers(false, false, &a, &b, &c);
  }
  plane.a = a;
  plane.b = b;
  plane.c = c;
  plane.fronto = !fit_x && !fit_y;
  double ss = 0;
  int n = 0;
  for (const auto& p : points) {
    const double r = p.d - plane(p.x, p.y);
    if (std::abs(r) <= t) {
      ss += r * r;
      ++n;
    }
  }
  plane.inliers = n;
  plane.residual = n ? std::sqrt(ss / n) : 0.0;
  plane.valid = std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
  return plane;
}

Plane FitPlaneLeastSquaresReference(const std::vector<DisparityPoint>& points) {
  Plane plane;
  if (points.size() < 3) return plane;
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd y(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double s = std::sqrt(points[i].weight);
    A(static_cast<Eigen::Index>(i), 0) = s * points[i].x;
    A(static_cast<Eigen::Index>(i), 1) = s * points[i].y;
    A(static_cast<Eigen::Index>(i), 2) = s;
    y(static_cast<Eigen::Index>(i)) = s * points[i].d;
  }
  Eigen::Vector3d sol = A.colPivHouseholderQr().solve(y);
  plane.a = sol(0);
  plane.b = sol(1);
  plane.c = sol(2);
  plane.fronto = false;
  plane.valid = sol.allFinite();
  plane.inliers = static_cast<int>(points.size());
  return plane;
}

}  // namespace segstereo
