// Plane selection on the segment graph: each segment picks, among its own
// plane and the planes of its graph neighbours, the one under which its
// pixels (a fixed number of samples per segment) look most alike in the two
// views (census Hamming distance, interpolated between integer disparities;
// disparities in fixed point, 1/256 px, so that sums are integers and a
// local-search move undone restores the exact previous cost). Run as forward and backward passes, good
// planes propagate along the graph (PatchMatch-like, in segment space). The
// work is O(segments * neighbours * samples), independent of the disparity
// range.
#pragma once

#include <cstdint>
#include <vector>

#include "segstereo/census.hpp"
#include "segstereo/image.hpp"
#include "segstereo/plane_fit.hpp"
#include "segstereo/segment.hpp"
#include "segstereo/segment_graph.hpp"
#include "segstereo/segment_groups.hpp"
#include "segstereo/span_table.hpp"
#include "segstereo/threads.hpp"

namespace segstereo {

struct PlaneSelectorOptions {
  // Pixels sampled per segment (evenly through its spans); all of a smaller
  // segment's pixels are used. >= 1.
  int samples = 64;
  // Larger units get one sample per sample_area pixels, up to max_samples
  // (sample_area 0: every unit gets `samples`). >= 0, >= 1.
  std::int64_t sample_area = 128;
  int max_samples = 512;
  // Forward + backward sweeps over the segments. >= 0 (0 = off).
  int passes = 2;
  // Census pattern of the photo-consistency cost (census.hpp names, at most 32 comparisons).
  std::string pattern = "dense5x5";
  // A reliable segment keeps its own plane unless a candidate's cost is
  // below keep_ratio times its own. (0, 1].
  double keep_ratio = 0.9;
  // Samples whose correspondence falls outside the right view cost this
  // fraction of the comparisons. [0, 1].
  double outside_cost = 0.5;
  // Local plane search: segments with at least this many pixels also try
  // perturbations of their current plane (offset by +-step, +-step/2, ...,
  // down to min_step pixels of disparity, and slopes changed by the same
  // step across the segment's extent), keeping what lowers the cost. The
  // cost interpolates between integer disparities, so this reaches sub-pixel
  // precision. refine_area = 0: every segment; < 0: none.
  std::int64_t refine_area = 64;
  double refine_step = 2.0;     // (0, 4096], pixels
  double refine_min_step = 0.25;  // (0, refine_step]
  // A perturbation is kept only if it lowers the cost by this fraction (the
  // samples are few: without a margin the search fits their noise). [0, 1).
  double refine_margin = 0.0;
  // Scan order of a sweep. true: with threads >= 2 wavefronts of mutually
  // non-adjacent units (a unit is scanned as soon as its neighbours before it
  // are done), with one thread id order; the local search reading cached
  // Hamming distances and skipping moves whose outcome is known. false: one unit at a time in id
  // order, every cost read from the images and every move evaluated: the
  // plain sweep kept as the test oracle. Both give the same planes (a unit
  // reads only its neighbours' planes, and the wavefronts keep the order of
  // every adjacent pair).
  bool wavefronts = true;
  // A unit whose plane is not its own (not reliable) also tries, on its
  // first scan, the plane fitted to its own points (the own_fits argument
  // of SelectPlanes): a fit too weakly supported to be trusted alone
  // (few points, few inliers) is often closer than what the fill gave it
  // from a neighbour. One cost per such unit. false: own fits are ignored.
  bool own_fits = true;
  // Planes are evaluated clamped to this range.
  double min_disparity = 0.0;
  double max_disparity = 1e30;

  void Check() const;
};

struct PlaneSelectorStats {
  std::int64_t evaluations = 0;  // (segment, candidate) costs computed
  std::int64_t changed = 0;      // segments whose plane changed
};

// Updates `planes` in place (planes[i] for unit i; invalid planes are
// candidates for nobody and may receive one). The units are the segments
// themselves (groups == nullptr; they need their spans), or the groups of
// `groups` (graph, planes and reliable then index groups, and each group's
// pixels are its members' spans). `reliable` marks units whose plane came
// from their own match. threads >= 2 computes the two views' census in
// parallel and scans the units of each wavefront of a sweep in parallel
// (threads <= 1: one thread; at most one per unit); results do not depend on
// it. threads > kMaxThreads (threads.hpp) is an InvalidArgument.
void SelectPlanes(const ImageView& left, const ImageView& right, const std::vector<Segment>& segments,
                  const SegmentGroups* groups, const SegmentGraph& graph, const std::vector<bool>& reliable,
                  const PlaneSelectorOptions& options, std::vector<Plane>* planes,
                  PlaneSelectorStats* stats = nullptr, int threads = 1);

// The same with the groups' members' spans from a span table (entry i:
// segment i), the Segments themselves no longer needed. Identical planes.
// Either form throws InvalidArgument for a span outside the views or a plane
// marked valid with a non-finite coefficient.
// right_census: the right view's census, possibly partly computed by other
// threads (census.hpp; the bands left are computed here, and it is complete
// afterwards); it must be of `right` (the same view) and of options.pattern,
// else InvalidArgument. Null: computed here. Identical planes either way.
// own_fits: each unit's plane fitted to its own points, whether reliable or
// not (entry i for unit i, invalid: none); with options.own_fits an extra
// candidate of the units not marked reliable. Null: none. Its size must be
// the units', else InvalidArgument.
void SelectPlanes(const ImageView& left, const ImageView& right, const SpanTable& spans, const SegmentGroups& groups,
                  const SegmentGraph& graph, const std::vector<bool>& reliable, const PlaneSelectorOptions& options,
                  std::vector<Plane>* planes, PlaneSelectorStats* stats = nullptr, int threads = 1,
                  CensusImage32* right_census = nullptr, const std::vector<Plane>* own_fits = nullptr);

}  // namespace segstereo
