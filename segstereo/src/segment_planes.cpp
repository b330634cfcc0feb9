#include "segstereo/segment_planes.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "segstereo/errors.hpp"

namespace segstereo {

void SegmentPlaneOptions::Check() const {
  if (!(consistency > 0)) throw InvalidArgument("SegmentPlaneOptions.consistency must be > 0");
  if (!(slant_allowance >= 0)) throw InvalidArgument("SegmentPlaneOptions.slant_allowance must be >= 0");
  if (!(single_weight > 0 && single_weight <= 1))
    throw InvalidArgument("SegmentPlaneOptions.single_weight must be in (0, 1]");
  if (!(contrast_scale >= 0)) throw InvalidArgument("SegmentPlaneOptions.contrast_scale must be >= 0");
  if (min_inliers < 1) throw InvalidArgument("SegmentPlaneOptions.min_inliers must be >= 1");
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1))
    throw InvalidArgument("SegmentPlaneOptions.min_inlier_ratio must be in [0, 1]");
}

SegmentPlanes FitSegmentPlanes(const std::vector<SampledRow>& left_rows,
                               const std::vector<std::vector<EdgeMatch>>& matches, std::size_t segment_count,
                               const SegmentPlaneOptions& o, const PlaneFitOptions& po) {
  o.Check();
  po.Check();
  if (matches.size() != left_rows.size())
    throw InvalidArgument("FitSegmentPlanes: one match list per sampled row is needed");
  std::vector<std::vector<DisparityPoint>> pts(segment_count);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> ed;  // disparity per edge of the row, NaN if unmatched
  for (std::size_t r = 0; r < left_rows.size(); ++r) {
    const SampledRow& row = left_rows[r];
    const std::size_t n = row.runs.size();
    ed.assign(n ? n - 1 : 0, nan);
    for (const EdgeMatch& m : matches[r]) {
      if (m.edge < 0 || static_cast<std::size_t>(m.edge) >= ed.size())
        throw InvalidArgument("FitSegmentPlanes: edge index out of range in row " + std::to_string(row.y));
      ed[static_cast<std::size_t>(m.edge)] = m.disparity;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const RowRun& run = row.runs[k];
      if (run.segment < 0) continue;  // a merged block of small segments
      if (static_cast<std::size_t>(run.segment) >= segment_count)
        throw InvalidArgument("FitSegmentPlanes: run with segment id " + std::to_string(run.segment) +
                              " outside 0.." + std::to_string(segment_count - 1));
      const float da = k > 0 ? ed[k - 1] : nan;      // left boundary
      const float db = k + 1 < n ? ed[k] : nan;      // right boundary
      auto& out = pts[static_cast<std::size_t>(run.segment)];
      const bool ha = !std::isnan(da), hb = !std::isnan(db);
      const double y = row.y;
      // Edges of low contrast are placed less precisely (noise moves the
      // crossing): weight c^2 / (c^2 + c0^2) by the colour step across them.
      auto contrast_weight = [&](std::size_t a, std::size_t b) {
        if (o.contrast_scale <= 0) return 1.0;
        double c = 0;
        for (std::size_t ch = 0; ch < 3; ++ch)
          c += std::abs(static_cast<double>(row.runs[a].colour[ch]) - row.runs[b].colour[ch]);
        c /= 3;
        return c * c / (c * c + o.contrast_scale * o.contrast_scale);
      };
      const double wa = k > 0 ? contrast_weight(k - 1, k) : 0.0;
      const double wb = k + 1 < n ? contrast_weight(k, k + 1) : 0.0;
      if (ha && hb) {
        const double len = run.right - run.left;
        if (std::abs(da - db) <= o.consistency + o.slant_allowance * len) {
          out.push_back({run.left, y, da, wa});
          out.push_back({run.right, y, db, wb});
        } else if (da < db) {
          out.push_back({run.left, y, da, o.single_weight * wa});
        } else {
          out.push_back({run.right, y, db, o.single_weight * wb});
        }
      } else if (ha) {
        out.push_back({run.left, y, da, o.single_weight * wa});
      } else if (hb) {
        out.push_back({run.right, y, db, o.single_weight * wb});
      }
    }
  }
  SegmentPlanes res;
  res.planes.resize(segment_count);
  res.reliable.assign(segment_count, false);
  res.points.assign(segment_count, 0);
  res.point_begin.assign(segment_count + 1, 0);
  for (std::size_t i = 0; i < segment_count; ++i) res.point_begin[i + 1] = res.point_begin[i] + pts[i].size();
  res.point_data.reserve(res.point_begin[segment_count]);
  for (const auto& p : pts) res.point_data.insert(res.point_data.end(), p.begin(), p.end());
  for (std::size_t i = 0; i < segment_count; ++i) {
    const auto& p = pts[i];
    res.points[i] = static_cast<std::int32_t>(p.size());
    if (p.empty()) continue;
    res.planes[i] = FitPlane(p, po);
    const Plane& pl = res.planes[i];
    res.reliable[i] = pl.valid && pl.inliers >= o.min_inliers &&
                      pl.inliers >= o.min_inlier_ratio * static_cast<double>(p.size());
  }
  return res;
}

}  // namespace segstereo
