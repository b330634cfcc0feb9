// Plane smoothing on the segment graph: a unit's plane is refitted from its
// own edge points plus those of its neighbours whose planes agree with it, so
// that the small pieces of one surface share the support of the whole
// surface (less noise), while neighbours across a depth edge (disagreeing
// planes) are left out.
#pragma once

#include <vector>

#include "segstereo/plane_fit.hpp"
#include "segstereo/segment.hpp"
#include "segstereo/segment_graph.hpp"
#include "segstereo/segment_planes.hpp"

namespace segstereo {

struct PlaneSmoothingOptions {
  // Passes (each refits every unit from the previous pass's planes). >= 0; 0 = off.
  int passes = 0;
  // A neighbour agrees when the two planes differ by at most this many
  // pixels of disparity at both units' centroids. > 0.
  double agreement = 1.0;
  // Weight of a neighbour's points relative to the unit's own. (0, 1].
  double neighbour_weight = 0.5;

  void Check() const;
};

// Refits planes[i] (for units with own points, planes[i] valid) from the
// points in `support` (per unit, as FitSegmentPlanes returns them). units
// are the graph's vertices (their centroids are used). Deterministic.
void SmoothPlanes(const std::vector<Segment>& units, const SegmentGraph& graph, const SegmentPlanes& support,
                  const PlaneSmoothingOptions& options, const PlaneFitOptions& plane_options,
                  std::vector<Plane>* planes);

}  // namespace segstereo
