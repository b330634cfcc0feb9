// StereoMatcher: the segstereo pipeline. It only orchestrates the stages,
// each in its own file:
//   LineSegmenter (both views, in parallel, grouping small segments)
//   -> MatchScanlines (edges of the sampled rows, DP) -> FitSegmentPlanes
//   (kDescriptor instead: MatchSegments -> FitPlane per matched segment)
//   -> SegmentGraph fill -> SelectPlanes -> SmoothPlanes -> PaintDisparity
//   -> optional census refinement -> optional left-right check.
#pragma once

#include <cstdint>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/page_allocator.hpp"
#include "segstereo/plane_fit.hpp"
#include "segstereo/rasterizer.hpp"
#include "segstereo/plane_selector.hpp"
#include "segstereo/plane_smoothing.hpp"
#include "segstereo/refiner.hpp"
#include "segstereo/scanline_matcher.hpp"
#include "segstereo/segment_planes.hpp"
#include "segstereo/segment_graph.hpp"
#include "segstereo/segment_matcher.hpp"
#include "segstereo/segmenter.hpp"
#include "segstereo/threads.hpp"

namespace segstereo {

// The segmenter settings the matcher is tuned for (docs/MATCHER.md): colour
// runs and fine linking, so that segments rarely straddle two surfaces; the
// many small segments this makes are grouped afterwards.
SegmenterOptions MatcherSegmenterOptions();

struct MatcherOptions {
  // Pixel bounds of the disparity search (optional). max_disparity = +inf:
  // bounded only by the number of hypotheses (scanline.candidates; with
  // kDescriptor, matching.candidates).
  // These override matching.min/max_disparity and the raster clamp.
  double min_disparity = 0.0;
  double max_disparity = std::numeric_limits<double>::infinity();

  // The same options segment both views; defaults from MatcherSegmenterOptions().
  SegmenterOptions segmenter = MatcherSegmenterOptions();

  // Correspondence strategy:
  //   kScanline: edges of the runs on sampled rows aligned by dynamic
  //     programming (scanline_matcher.hpp), planes per segment from the
  //     matched edges (segment_planes.hpp);
  //   kDescriptor: whole segments matched by their descriptors only
  //     (segment_matcher.hpp).
  enum class Correspondence { kScanline, kDescriptor };
  Correspondence correspondence = Correspondence::kScanline;
  ScanlineOptions scanline;        // kScanline
  SegmentPlaneOptions segment_planes;  // kScanline
  // kScanline: rows sampled over the image height (min(sampled_rows,
  // height) rows spread evenly, SampledRowPositions), so the work does not
  // grow with the resolution. >= 1.
  int sampled_rows = 240;
  // kScanline: map the right view's run colours to the left's per-channel
  // mean and spread first (MatchColourStatistics), for cameras whose
  // exposure or white balance differ.
  bool normalise_colours = true;
  // kScanline: small segments join their most similar neighbour
  // (segment_groups.hpp) in both views; planes, graph and selection then work
  // on groups, and the edges between runs of one group are not matched.
  bool group_small = true;
  // kScanline: on the sampled rows, runs shorter than this fraction of the
  // width join their most similar neighbour run before the edge matching
  // (texture specks are not edges; the edge count per row then does not grow
  // with the resolution). [0, 0.1].
  double min_run_fraction = 0.003;
  SegmentMatcherOptions matching;  // kDescriptor: hypotheses, filters, cost weights
  PlaneFitOptions plane;
  SegmentGraphOptions graph;
  // After the fill, segments choose among their own and their neighbours'
  // planes by census photo-consistency (plane_selector.hpp); passes = 0: off.
  PlaneSelectorOptions selection;
  // Then planes are refitted with the points of agreeing neighbours
  // (plane_smoothing.hpp); passes = 0: off. kScanline only.
  PlaneSmoothingOptions smoothing;

  // Segments smaller than this fraction of the image area (or than
  // segmenter.min_segment_area, whichever is larger) are not matched but
  // filled from neighbours, so the matching work follows the scene, not the
  // resolution. [0, 1).
  double min_segment_fraction = 2e-5;
  // A match is reliable (a plane source for the fill) when its cost is at
  // most this, it passed the uniqueness ratio and the mutual check (when
  // required), and its plane has at least min_plane_inliers edge points.
  double max_match_cost = 1.2;  // > 0
  bool require_unique = true;
  bool require_mutual = true;
  int min_plane_inliers = 4;    // >= 1

  // Census refinement around the painted planes (refiner.hpp): per-pixel
  // detail the segment planes cannot carry, at O(pixels * (2*radius + 2)).
  bool refinement = false;
  RefinerOptions refine;  // its min/max_disparity are overridden by the bounds above

  // Left-right check: also compute the right view's map (the same pipeline on
  // the mirrored, swapped pair) and invalidate left pixels whose
  // correspondence disagrees by more than lr_tolerance pixels. Doubles the work.
  bool lr_check = false;
  double lr_tolerance = 1.0;  // > 0

  // Threads: the two views are segmented in parallel when >= 2, and the
  // matching splits over this many (a stage never starts more than it has
  // pieces of work). Output is bit-identical for any value.
  // [1, kMaxThreads] (1024, threads.hpp). If the system cannot start that
  // many, Compute throws std::system_error (Python: RuntimeError).
  int threads = 2;
  // Keep the left and right label images in the result (4 bytes per pixel each).
  bool keep_labels = false;
  // Paint the per-pixel confidence (4 bytes per pixel). Validity needs no
  // extra image: a pixel is valid iff its disparity is finite.
  bool keep_confidence = false;
  // Before the plane selection (the call's peak: the right census and the
  // samples are allocated then), return the free pages of malloc's heap to
  // the system (glibc malloc_trim; elsewhere nothing). The blocks the
  // earlier stages freed (5-8 MB at 6 MP) would otherwise stay resident
  // through it: the one-thread peak at 6 MP falls from 42 to 37 MB
  // (docs/MATCHER.md, "Eighth session"). The price is page faults when the
  // heap grows again: a loop of one-thread 6 MP calls without kept buffers
  // takes about 3 % longer per call. Process-wide: other threads' free pages
  // go too. Not done by a matcher that keeps its buffers (video: keep_buffers
  // below). Output does not depend on it.
  bool trim_heap = true;
  // With two or more threads, the side that ends segmenting and grouping its
  // view first computes bands of the right view's census (the plane
  // selection's) while the other side is still at work; the selection
  // computes the rest. Time for memory: at 6 MP with two threads the call
  // takes 3-5 % less (paired calls alternated in one process), but the
  // census (4 bytes per pixel) is then resident beside the groupings'
  // arrays, and the two-thread peak rises by up to 13 MB (docs/MATCHER.md,
  // "Ninth session"). No effect with one thread. Output does not depend on it.
  bool census_ahead = false;

  void Check() const;
};

// Named settings for the speed / accuracy trade (docs/MATCHER.md, "Presets").
//   kAccurate: MatcherOptions() as it is, the settings chosen for accuracy.
//   kFast: the same with grey segmentation (segmenter.colour = false): both
//     views are segmented on one channel instead of three, which makes fewer,
//     larger segments, so every later stage has less to do as well. 1.1-1.7x
//     faster at 6 MP and less accurate (mean bad2.0 over the training
//     scenes 12.6 -> 15.2, SGBM 16.0); docs/MATCHER.md has the measurements.
// Fields set after the preset override it (the preset is a starting point).
enum class MatcherPreset { kAccurate, kFast };
MatcherOptions PresetMatcherOptions(MatcherPreset preset);
// "accurate" or "fast"; InvalidArgument naming the allowed names otherwise.
MatcherPreset ParseMatcherPreset(const std::string& name);
const char* MatcherPresetName(MatcherPreset preset);

struct MatchTimings {  // milliseconds, wall clock
  double segmentation = 0;  // both views (in parallel when threads >= 2)
  double grouping = 0;      // small segments into groups, runs of the sampled rows; with
                            // census_ahead also the bands of the right census computed then
  double matching = 0;      // correspondence and plane fits (segment space)
  double graph = 0;         // adjacency graph and fill
  double selection = 0;     // plane selection on the graph
  double painting = 0;      // dense disparity and confidence
  double refinement = 0;    // census refinement (0 when off)
  double lr_check = 0;      // includes the right view's whole pipeline
  double total = 0;
};

struct MatcherStats {
  std::int64_t left_segments = 0, right_segments = 0;
  std::int64_t left_groups = 0, right_groups = 0;  // after grouping small segments
  std::int64_t matchable = 0;       // left segments not small
  std::int64_t matched = 0;         // with a best right segment
  std::int64_t reliable = 0;        // groups that are plane sources
  std::int64_t filled = 0;          // groups whose plane came over the graph
  std::int64_t unfilled = 0;        // groups without a plane (+inf)
  std::int64_t pairs_evaluated = 0;  // kScanline: DP cells (edge pairs); kDescriptor: segment pairs
  std::int64_t min_segment_area = 0;  // the area threshold used
  std::int64_t refined_pixels = 0;    // pixels the refiner moved off their plane
  // Work counts of the correspondence (also the hardware model's cost model,
  // hdl_model/include/segstereo/hdl/workload.hpp): kScanline sampled rows and their edges after
  // grouping and short-run absorption, plane-fit points, adjacencies of the
  // unit graph, plane-selection (unit, candidate) evaluations.
  std::int64_t sampled_rows = 0;
  std::int64_t left_edges = 0, right_edges = 0;
  std::int64_t plane_points = 0;
  std::int64_t graph_edges = 0;
  std::int64_t selection_evaluations = 0;
};

struct MatchResult {
  DisparityImage disparity;  // float32, left reference, +inf invalid
  Image<float> confidence;   // [0, 1] per pixel, 0 where invalid; empty unless keep_confidence
  LabelImage labels;         // left segment ids (empty unless keep_labels)
  LabelImage right_labels;   // right segment ids (empty unless keep_labels)
  // Per left segment (index = segment id = label):
  std::vector<Plane> planes;               // the plane it was painted with (invalid: +inf)
  std::vector<std::int32_t> group;         // its group (segment_groups.hpp)
  std::vector<std::uint8_t> reliable;      // 1 if its group's plane came from its own matches
  std::vector<std::int32_t> plane_source;  // group whose match gave the plane, -1 none
  std::vector<SegmentMatch> matches;       // kDescriptor only: the segment-space match
  MatchTimings timings;
  MatcherStats stats;
};

// keep_buffers: keep the large working buffers between calls, so that frame
// after frame the kernel does not zero fresh pages for them
// (page_allocator.hpp, BlockPool; docs/MATCHER.md): the right view's census
// image, the grouping's per-segment arrays and the segment records of the
// streamed views (about 50 MB at 6 MP) come from the matcher's pool and go
// back to it (the records' blocks sized by the last call), the disparity is painted into
// the census image's block once the selection is done with it, and a
// disparity image the caller frees later goes back to the pool too (it
// holds the pool alive) and serves a later census. The price is memory:
// what is kept stays resident between calls (kept_bytes()), and the
// grouping's arrays add to a call's peak. Without it (the default) every
// call maps its buffers afresh and unmaps them as it goes. Output does not
// depend on it. Compute may be called from several threads at once.
class StereoMatcher {
 public:
  explicit StereoMatcher(const MatcherOptions& options = MatcherOptions{}, bool keep_buffers = false);
  // A copy has the same options and policy, and no buffers yet; a move takes
  // the buffers along (the moved-from matcher may only be assigned or destroyed).
  StereoMatcher(const StereoMatcher& o) : StereoMatcher(o.options_, o.ws_ != nullptr) {}
  StereoMatcher& operator=(const StereoMatcher& o);
  StereoMatcher(StereoMatcher&&) noexcept = default;
  StereoMatcher& operator=(StereoMatcher&&) noexcept = default;
  ~StereoMatcher();

  const MatcherOptions& options() const { return options_; }
  // left and right: same size, channels and type (uint8/uint16, 1/3/4
  // channels, any row stride; or float32 with every sample finite in [0, 1],
  // matched as its uint16 copy, image.hpp FloatToU16). Throws
  // InvalidArgument / TypeMismatch.
  MatchResult Compute(const ImageView& left, const ImageView& right) const;
  // The same into *result, painting into the storage of result->disparity
  // when it is large enough (a video loop reusing one MatchResult gets no
  // fresh pages for the output either). If the inputs are rejected,
  // *result is untouched.
  void Compute(const ImageView& left, const ImageView& right, MatchResult* result) const;

  bool keeps_buffers() const { return ws_ != nullptr; }
  std::size_t kept_bytes() const;  // working buffers kept now (0 without keep_buffers)
  void ReleaseBuffers();           // returns them to the system

 private:
  void Run(const ImageView& left, const ImageView& right, MatchResult& result) const;
  MatcherOptions options_;
  struct Workspace;  // the pool and last call's sizes (stereo_matcher.cpp)
  std::shared_ptr<Workspace> ws_;  // null: nothing kept (keep_buffers false, or moved from)
};

}  // namespace segstereo
