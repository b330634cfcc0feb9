// The correspondence workload of one frame: what the DP and the processor
// have to do, in units the cost model prices (options.hpp, cpu_cycles_per_*).
//
// Sources: MeasureWorkload runs the software matcher (StereoMatcher) on the
// pair with the hardware's settings and takes its counts (MatcherStats), so
// the DP cells and the segment-level work are exactly the software's. Without
// it the model estimates the segment-level counts from what the fabric sees
// (EstimateWorkload: ratios measured on the Middlebury 2014 Q scenes, below)
// and counts the DP cells on its own runs.
#pragma once

#include <cstdint>
#include <string>

#include "segstereo/hdl/options.hpp"
#include "segstereo/image.hpp"

namespace segstereo::hdl {

struct FrameWorkload {
  std::string source = "model";       // "model", "matcher" or "given"
  double dp_cells = 0;                 // DP cells of the frame; 0: the model counts them itself
  std::int64_t runs = 0;               // runs of the left run map (processor: adjacency, spans)
  std::int64_t segments = 0;           // segments of both views
  std::int64_t units = 0;              // groups: planes fitted, filled and selected
  std::int64_t plane_points = 0;       // edge points into the plane fits
  std::int64_t graph_edges = 0;        // adjacencies of the unit graph
  std::int64_t selection_evaluations = 0;  // plane selection: (unit, candidate plane) costs
};

// Processor cycles of the frame's segment-level job.
double SegmentWorkCycles(const FrameWorkload& w, const HwOptions& o);

// The software matcher's workload on this pair (runs StereoMatcher: seconds
// on large pairs). The matcher uses the hardware's segmenter settings (with
// the adjacency lists it needs for its graph), sampled rows, candidates,
// skips, short-run fraction and disparity bounds.
FrameWorkload MeasureWorkload(const ImageView& left, const ImageView& right, const HwOptions& o);

// Ratios of the model estimate (means over the ten Middlebury 2014 Q scenes
// with the matcher's defaults, docs/HARDWARE.md).
struct WorkloadRatios {
  double cells_per_model_cell = 0.78;   // matcher DP cells per cell the model counts on its own runs
  double units_per_matchable = 1.39;    // groups per left segment with area >= the matcher's minimum
  double points_per_edge = 0.58;        // plane-fit points per left DP edge the model counts
  double graph_edges_per_unit = 2.81;   // adjacencies per group
  double selections_per_unit = 13.1;    // plane-selection evaluations per group
};
WorkloadRatios DefaultWorkloadRatios();

// The model's estimate from counts the fabric sees.
FrameWorkload EstimateWorkload(std::int64_t left_runs, std::int64_t segments_both_views,
                               std::int64_t left_matchable, std::int64_t dp_left_edges,
                               const WorkloadRatios& ratios = DefaultWorkloadRatios());

}  // namespace segstereo::hdl
