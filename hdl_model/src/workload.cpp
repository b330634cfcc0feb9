#include "segstereo/hdl/workload.hpp"

#include <algorithm>
#include <cmath>

#include "segstereo/stereo_matcher.hpp"

namespace segstereo::hdl {

double SegmentWorkCycles(const FrameWorkload& w, const HwOptions& o) {
  return o.cpu_cycles_per_frame + static_cast<double>(w.runs) * o.cpu_cycles_per_run +
         static_cast<double>(w.segments) * o.cpu_cycles_per_segment +
         static_cast<double>(w.units) * o.cpu_cycles_per_unit +
         static_cast<double>(w.plane_points) * o.cpu_cycles_per_point +
         static_cast<double>(w.graph_edges) * o.cpu_cycles_per_graph_edge +
         static_cast<double>(w.selection_evaluations) * o.cpu_cycles_per_selection;
}

FrameWorkload MeasureWorkload(const ImageView& left, const ImageView& right, const HwOptions& o) {
  o.Check();
  MatcherOptions mo;
  mo.segmenter = o.segmenter;
  mo.segmenter.neighbours = true;  // the matcher's graph needs them
  mo.min_segment_fraction = o.min_segment_fraction;
  mo.sampled_rows = o.sampled_rows;
  mo.min_run_fraction = o.min_run_fraction;
  mo.scanline.candidates = o.candidates;
  mo.scanline.max_skip = o.max_skip;
  mo.scanline.slack = o.slack;
  mo.min_disparity = o.min_disparity;
  mo.max_disparity = o.max_disparity;
  mo.threads = 1;
  const MatchResult r = StereoMatcher(mo).Compute(left, right);
  const MatcherStats& s = r.stats;
  FrameWorkload w;
  w.source = "matcher";
  w.dp_cells = static_cast<double>(s.pairs_evaluated);
  // The left run map is the fabric's own (the same runs): the simulation
  // fills w.runs; the matcher does not return its segments.
  w.segments = s.left_segments + s.right_segments;
  w.units = s.left_groups;
  w.plane_points = s.plane_points;
  w.graph_edges = s.graph_edges;
  w.selection_evaluations = s.selection_evaluations;
  return w;
}

WorkloadRatios DefaultWorkloadRatios() { return WorkloadRatios{}; }

FrameWorkload EstimateWorkload(std::int64_t left_runs, std::int64_t segments_both_views, std::int64_t left_matchable,
                               std::int64_t dp_left_edges, const WorkloadRatios& q) {
  FrameWorkload w;
  w.source = "model";
  w.runs = left_runs;
  w.segments = segments_both_views;
  w.units = std::max<std::int64_t>(1, std::llround(q.units_per_matchable * static_cast<double>(left_matchable)));
  w.plane_points = std::llround(q.points_per_edge * static_cast<double>(dp_left_edges));
  w.graph_edges = std::llround(q.graph_edges_per_unit * static_cast<double>(w.units));
  w.selection_evaluations = std::llround(q.selections_per_unit * static_cast<double>(w.units));
  return w;
}

}  // namespace segstereo::hdl
