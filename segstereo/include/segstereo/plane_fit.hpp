// Disparity planes d = a*x + b*y + c fitted robustly (Eigen) to edge
// correspondences of a matched segment pair.
#pragma once

#include <vector>

namespace segstereo {

// One observed disparity at an image position of the left view.
struct DisparityPoint {
  double x = 0;       // left-image x (pixel centres at integers)
  double y = 0;       // row
  double d = 0;       // disparity observed there
  double weight = 1;  // prior weight (> 0)
};

struct Plane {
  double a = 0, b = 0, c = 0;  // d(x, y) = a*x + b*y + c
  bool valid = false;
  bool fronto = true;          // a = b = 0 was imposed (too little support for a slant)
  int inliers = 0;             // points within the inlier band after fitting
  double residual = 0;         // robust RMS of inlier residuals (pixels)
  double operator()(double x, double y) const { return a * x + b * y + c; }
};

struct PlaneFitOptions {
  // Points farther than this from the fit are outliers (pixels of disparity). > 0.
  double inlier_threshold = 1.0;
  // Huber IRLS iterations after the initial median estimate. >= 0.
  int iterations = 4;
  // A slanted plane needs at least this many inliers... (>= 3)
  int min_points_slanted = 8;
  // ... and this extent of its points in x and in y (pixels), otherwise the
  // fit is fronto-parallel in that direction. >= 0.
  double min_extent_x = 8.0;
  double min_extent_y = 8.0;
  // Largest |a| and |b| accepted (disparity change per pixel); steeper fits
  // fall back to fronto-parallel. A surface slanted so much that its
  // disparity changes by 1 px per pixel is seen edge-on. In (0, 1).
  double max_slope = 0.5;

  void Check() const;
};

// Robust plane fit: starts from `initial` when given and valid (else from the
// weighted median disparity), then Huber-weighted least squares (3x3 normal
// equations) restricted to the slants the points' extents support.
// Deterministic. Returns valid=false for no points.
Plane FitPlane(const std::vector<DisparityPoint>& points, const PlaneFitOptions& options,
               const Plane* initial = nullptr);

// Oracle for tests: plain least squares over all points (no robustness,
// no slope limits), solved with Eigen's column-pivoting QR.
Plane FitPlaneLeastSquaresReference(const std::vector<DisparityPoint>& points);

}  // namespace segstereo
