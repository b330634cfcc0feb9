// Scanline edge matching on sampled rows: the correspondence stage that works
// on the runs (1-D segments) the line-wise segmenter produces. On a fixed
// number of sampled rows, the boundaries between runs (intensity edges, with
// the colours on both sides) of the left row are aligned with those of the
// right row by dynamic programming under the ordering constraint, with
// occlusion gaps and a smoothness term. The work per row is
// O(edges * candidates * (max_skip+1)^2) and the number of rows is fixed, so
// it follows the scene's segment count, not the pixel count or the pixel
// disparity range (candidates are counted in edges along the row).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/segment.hpp"
#include "segstereo/threads.hpp"

namespace segstereo {

// One run of a sampled row.
struct RowRun {
  std::int32_t x0 = 0, x1 = 0;         // pixels [x0, x1)
  float left = 0, right = 0;           // sub-pixel boundaries (see EdgeSample)
  std::array<float, 3> colour{};       // mean per channel (8-bit units), channels as the view
  std::int32_t segment = -1;           // id of the segment the run belongs to
  // Census (dense 5x5 on grey) of the last pixel of the run (low 24 bits)
  // and of the first pixel of the next run (high 24 bits): a local,
  // lighting-invariant description of the run's right boundary.
  std::uint64_t edge_census = 0;
};

struct SampledRow {
  std::int32_t y = 0;
  std::vector<RowRun> runs;  // sorted by x, covering the row
};

// The runs of rows y = first_row, first_row + stride, ... of a segmented view,
// from the segments' spans (keep_spans), with colours and sub-pixel
// boundaries measured on `image` (grey or the first 3 channels; uint16 input
// in 8-bit units via intensity_scale).
// merge_small: consecutive runs of small segments (Segment::small) become
// one run with segment = -1, so that only boundaries of matchable segments
// (and of texture blocks) are edges: the edge count per row then follows the
// matchable segments, which min_segment_area keeps independent of the resolution.
std::vector<SampledRow> ExtractSampledRows(const std::vector<Segment>& segments, const ImageView& image,
                                           int stride, int first_row, double intensity_scale,
                                           bool merge_small = false);

// The rows the matcher samples: min(count, height) rows spread evenly over
// the height, y_k = floor((2k + 1) * height / (2n)), k = 0 .. n-1 (distinct,
// increasing, centred). The same count at every resolution, so the work of
// the correspondence does not grow with the height. count >= 1.
std::vector<std::int32_t> SampledRowPositions(int height, int count);

// The sampled rows at the given positions (sorted, distinct, inside the
// image); otherwise as above.
std::vector<SampledRow> ExtractSampledRows(const std::vector<Segment>& segments, const ImageView& image,
                                           const std::vector<std::int32_t>& rows, double intensity_scale,
                                           bool merge_small = false);

// Maps the run colours of `right` so that their per-channel mean and
// standard deviation (weighted by run length) equal those of `left`: a gain
// and offset between the cameras (exposure, white balance) then costs
// nothing. Works in segment space (the rows' runs), not on pixels.
void MatchColourStatistics(const std::vector<SampledRow>& left, std::vector<SampledRow>* right);

// The same in three steps, for segments that stream past (the right view is
// never stored): empty rows y = first_row, first_row + stride, ... < height;
// the runs of one segment on them; then sorting, the tiling check, optional
// small-run merging and the measurements.
std::vector<SampledRow> MakeSampledRows(int height, int stride, int first_row);
void CollectSampledRuns(const Segment& segment, int stride, int first_row, bool merge_small,
                        std::vector<SampledRow>* rows);
// The same for rows at any sorted, distinct positions (SampledRowPositions):
// a segment's runs go to the rows among `rows` inside its row range.
std::vector<SampledRow> MakeSampledRows(const std::vector<std::int32_t>& positions);
void CollectSampledRuns(const Segment& segment, bool merge_small, std::vector<SampledRow>* rows);
void FinishSampledRows(const ImageView& image, double intensity_scale, bool merge_small,
                       std::vector<SampledRow>* rows);

struct ScanlineOptions {
  // Right edges considered per left edge: the nearest ones at disparity >=
  // min_disparity - slack, walking to larger disparities. The disparity
  // range counted in edges. [1, kMaxCandidates]: the DP holds edges *
  // candidates states per row (12 bytes each, int32 state indices), so a
  // row of e edges needs e * candidates < 2^31 (checked per row).
  int candidates = 32;
  static constexpr int kMaxCandidates = 4096;
  // Optional pixel bounds (max = +inf: none) and their slack. Finite min.
  double min_disparity = 0.0;
  double max_disparity = std::numeric_limits<double>::infinity();
  double slack = 1.0;  // >= 0
  // Colour distance (mean per channel, 8-bit units) at which an edge side's
  // match cost reaches 1. > 0.
  double colour_tolerance = 24.0;
  // Cost of an unmatched edge (occluded, or seen in one view only). >= 0.
  double gap_cost = 0.6;
  // Smoothness between consecutive matched edges: w_smooth * min(|delta d|,
  // smooth_tolerance) / smooth_tolerance. >= 0 and > 0.
  double w_smooth = 0.5;
  double smooth_tolerance = 3.0;
  // Weight of the census term in an edge pair's cost (the rest is colour);
  // the census term saturates at census_saturation * 48 differing bits. [0, 1], (0, 1].
  double w_census = 0.5;
  double census_saturation = 0.35;
  // Unmatched edges allowed between two consecutive matches in each view
  // before the chain restarts (a restart forgets the ordering).
  // [0, kMaxSkip]: each DP cell looks back over up to (max_skip + 1) left
  // edges times min(max_skip + 1, candidates) right edges.
  int max_skip = 3;
  static constexpr int kMaxSkip = 1024;

  void Check() const;
};

// A matched left edge: edge e of a sampled row lies between runs e and e+1.
struct EdgeMatch {
  std::int32_t edge = 0;      // index of the left edge in its row
  std::int32_t right_edge = 0;
  float disparity = 0;        // left position - right position (sub-pixel)
  float cost = 0;             // match cost of the pair
};

struct ScanlineStats {
  std::int64_t rows = 0, left_edges = 0, right_edges = 0, matched = 0, cells = 0;
};

// Matches the edges of each left sampled row with those of the right row at
// the same y (rows must correspond one to one). Result per row, sorted by edge.
// Rows are independent: `threads` split them (at most one per row), with
// identical results. threads in [1, kMaxThreads] (threads.hpp).
//
// Cost model (minimised exactly by the dynamic programme; the tests check it
// against brute force): a matching is a sequence of edge pairs (i, j) with i
// increasing and j among i's candidates. Each pair costs
//   (1 - w_census) * colour + w_census * census,
// colour = 0.5 * min(1, min(dl, dr) / t) + 0.5 * min(1, max(dl, dr) / t) over
// the colour distances dl, dr of the two sides (t = colour_tolerance), and
// census = min(1, hamming / (48 * census_saturation)). Consecutive pairs are
// linked when both skip at most max_skip edges (j increasing), costing
// gap_cost per skipped edge (both rows) plus w_smooth * min(|delta d|,
// smooth_tolerance) / smooth_tolerance; otherwise the second starts a new
// chain, allowed only after at least max_skip + 1 skipped left edges, costing
// gap_cost per skipped left edge plus w_smooth. The first pair costs w_smooth
// plus gap_cost per left edge before it; left edges after the last pair cost
// gap_cost each; no match at all costs gap_cost per left edge.
std::vector<std::vector<EdgeMatch>> MatchScanlines(const std::vector<SampledRow>& left,
                                                   const std::vector<SampledRow>& right,
                                                   const ScanlineOptions& options, ScanlineStats* stats = nullptr,
                                                   int threads = 1);

}  // namespace segstereo
