// Segment-space correspondence: left segments matched to right segments from
// their descriptors only (segment.hpp). The work per left segment is bounded
// by the number of hypotheses (`candidates`, counted in segments along the
// scanline band) and the number of edge samples, never by the pixel count or
// the pixel disparity range.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "segstereo/plane_fit.hpp"
#include "segstereo/segment.hpp"
#include "segstereo/threads.hpp"

namespace segstereo {

struct SegmentMatcherOptions {
  // Hypotheses per left segment: the nearest compatible right segments along
  // the scanline band, walking from the minimum disparity towards larger
  // ones. The disparity range in segments. >= 1.
  int candidates = 24;
  // Pixel bounds on the disparity (optional): candidates whose estimated
  // disparity falls outside [min_disparity - slack, max_disparity + slack]
  // are skipped. max_disparity = +inf means no pixel bound.
  double min_disparity = 0.0;
  double max_disparity = std::numeric_limits<double>::infinity();
  double disparity_slack = 2.0;  // pixels, >= 0
  // Compatibility filters (cheap, before the edge cost):
  double min_row_overlap = 0.5;  // shared rows / rows of the shorter segment, in (0, 1]
  double max_height_ratio = 2.0; // taller / shorter row count, >= 1
  double max_area_ratio = 4.0;   // larger / smaller area, >= 1
  double max_colour_diff = 40.0; // mean |colour difference| per channel, 8-bit units, > 0
  // Units of the input per 8-bit level (1 for uint8, 257 for full-range uint16). > 0.
  double intensity_scale = 1.0;
  // Width of the views in pixels (StereoMatcher sets it). A boundary sample
  // on the image border (x = 0 or width - 1, in either view) is where the
  // frame cuts the segment, not an edge of it, and is not used. 0 = unknown.
  int image_width = 0;
  // Edge cost: per-row residuals of edge disparities from a robust line
  // d(y) along the segment, truncated at this many pixels. > 0.
  double edge_tolerance = 1.5;
  // When the two boundaries disagree, the smaller disparity is taken as the
  // segment's own (at an occlusion a boundary moves with the nearer
  // occluder) and this is added to the cost. >= 0.
  double occlusion_penalty = 0.35;
  // Disagreement allowed between the two boundaries' lines before the pair
  // counts as occluded: edge_tolerance + slant_allowance * width. >= 0.
  double slant_allowance = 0.1;
  // Cost weights (cost = edge/edge_tolerance + w_vertical*... + ...). >= 0.
  double w_vertical = 1.0;  // |dy0| + |dy1| over the shorter height, capped at 1
  double w_colour = 0.5;    // colour difference / max_colour_diff
  double w_area = 0.25;     // |log(area ratio)|
  // Selection: a match is unique when best < uniqueness * second best, the
  // second best taken among candidates whose disparity differs from the
  // best's by more than 2*edge_tolerance. In (0, 1].
  double uniqueness = 0.8;
  // Rows of the image are grouped into this many bands for the candidate
  // index (resolution independent). >= 1.
  int bands = 64;

  void Check() const;
};

// How one left segment and one right segment line up.
struct PairEvaluation {
  bool compatible = false;  // passed the cheap filters and shares >= 1 sampled row
  double cost = std::numeric_limits<double>::infinity();
  double disparity = 0;     // robust disparity at the segment's centre row
  double slope_y = 0;       // d(y) slope along the rows (from the edges used)
  bool left_edge_used = false, right_edge_used = false;
  int rows = 0;             // shared sampled rows
  int image_width = 0;      // the border rule it was evaluated with
};

// Evaluates one pair (both sides' descriptors; sample rows aligned by the
// power-of-two stride rule of segment.hpp).
PairEvaluation EvaluatePair(const Segment& left, const Segment& right, const SegmentMatcherOptions& options);

// Edge correspondences of a pair as points for the plane fit: for each shared
// sampled row, the left boundary (x = sub-pixel left edge, d = its
// displacement) and/or the right boundary, whichever the evaluation used.
std::vector<DisparityPoint> EdgeCorrespondences(const Segment& left, const Segment& right,
                                                const PairEvaluation& eval);

struct SegmentMatch {
  std::int32_t left = -1;         // left segment id
  std::int32_t right = -1;        // best right segment id, -1 if none
  float cost = std::numeric_limits<float>::infinity();
  float second_cost = std::numeric_limits<float>::infinity();  // best rival at another disparity
  float disparity = 0;            // at the left segment's centroid row
  bool unique = false;            // passed the uniqueness ratio
  bool mutual = false;            // the right segment's best left segment is this one
  std::int32_t evaluated = 0;     // candidates evaluated (for stats and tests)
  PairEvaluation eval;            // of the best pair
};

struct MatchStats {
  std::int64_t left_segments = 0, matchable = 0, pairs_evaluated = 0, matched = 0, unique = 0, mutual = 0;
};

// Matches every non-small left segment (indexed by id: left[i].id == i).
// image_height sizes the band index. Deterministic; `threads` > 1 splits the
// left segments into contiguous blocks with identical results (at most one
// per 256 segments). threads in [1, kMaxThreads] (threads.hpp).
std::vector<SegmentMatch> MatchSegments(const std::vector<Segment>& left, const std::vector<Segment>& right,
                                        int image_height, const SegmentMatcherOptions& options,
                                        int threads = 1, MatchStats* stats = nullptr);

// Oracle for tests: every right segment is a candidate (no band index, no
// K limit beyond the same ordering rule), evaluated with EvaluatePair.
std::vector<SegmentMatch> MatchSegmentsReference(const std::vector<Segment>& left,
                                                 const std::vector<Segment>& right,
                                                 const SegmentMatcherOptions& options);

}  // namespace segstereo
