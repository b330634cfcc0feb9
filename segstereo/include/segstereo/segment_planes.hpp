// Per-segment disparity planes from the scanline edge matches: each matched
// edge on a sampled row gives a disparity at a boundary of the runs on both
// of its sides; the runs' segments collect them and fit robust planes.
#pragma once

#include <cstdint>
#include <vector>

#include "segstereo/plane_fit.hpp"
#include "segstereo/scanline_matcher.hpp"
#include "segstereo/segment.hpp"

namespace segstereo {

struct SegmentPlaneOptions {
  // A run whose two boundary disparities differ by more than this (plus
  // slant_allowance * run length) is cut by an occlusion: only its smaller
  // (farther) boundary disparity is its own. > 0, pixels.
  double consistency = 1.5;
  double slant_allowance = 0.1;  // >= 0
  // Weight of a point that nothing confirms (one matched boundary, or the
  // farther end of an inconsistent run). (0, 1].
  double single_weight = 0.5;
  // Points are weighted c^2 / (c^2 + contrast_scale^2) by the colour step c
  // across their edge (8-bit units): faint edges are placed less precisely.
  // 0 = unweighted. >= 0.
  double contrast_scale = 0.0;
  // A plane is reliable when it has at least min_inliers inlier points and
  // at least min_inlier_ratio of its points are inliers. >= 1, [0, 1].
  int min_inliers = 2;
  double min_inlier_ratio = 0.5;

  void Check() const;
};

struct SegmentPlanes {
  std::vector<Plane> planes;   // per segment id; valid if it had points
  std::vector<bool> reliable;  // plane passes the support rules
  std::vector<std::int32_t> points;  // points collected per segment
  // The points themselves: segment i's are
  // point_data[point_begin[i] .. point_begin[i + 1]).
  std::vector<std::size_t> point_begin;
  std::vector<DisparityPoint> point_data;
};

// segment_count: number of left segments (ids 0 .. count-1 as in rows' runs).
SegmentPlanes FitSegmentPlanes(const std::vector<SampledRow>& left_rows,
                               const std::vector<std::vector<EdgeMatch>>& matches, std::size_t segment_count,
                               const SegmentPlaneOptions& options, const PlaneFitOptions& plane_options);

}  // namespace segstereo
