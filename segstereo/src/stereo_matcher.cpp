#include "segstereo/stereo_matcher.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "segstereo/errors.hpp"

namespace segstereo {

void MatcherOptions::Check() const {
  if (!std::isfinite(min_disparity))
    throw InvalidArgument("MatcherOptions.min_disparity must be finite, got " + std::to_string(min_disparity));
  if (std::isnan(max_disparity) || max_disparity < min_disparity)
    throw InvalidArgument("MatcherOptions: max_disparity (" + std::to_string(max_disparity) +
                          ") must be >= min_disparity (" + std::to_string(min_disparity) + ")");
  if (!(min_segment_fraction >= 0 && min_segment_fraction < 1))
    throw InvalidArgument("MatcherOptions.min_segment_fraction must be in [0, 1), got " +
                          std::to_string(min_segment_fraction));
  if (!(max_match_cost > 0))
    throw InvalidArgument("MatcherOptions.max_match_cost must be > 0, got " + std::to_string(max_match_cost));
  if (min_plane_inliers < 1)
    throw InvalidArgument("MatcherOptions.min_plane_inliers must be >= 1, got " + std::to_string(min_plane_inliers));
  if (!(lr_tolerance > 0))
    throw InvalidArgument("MatcherOptions.lr_tolerance must be > 0, got " + std::to_string(lr_tolerance));
  if (threads < 1) throw InvalidArgument("MatcherOptions.threads must be >= 1, got " + std::to_string(threads));
  segmenter.Check();
  SegmentMatcherOptions m = matching;
  m.min_disparity = min_disparity;
  m.max_disparity = max_disparity;
  m.Check();
  ScanlineOptions sc = scanline;
  sc.min_disparity = min_disparity;
  sc.max_disparity = max_disparity;
  sc.Check();
  segment_planes.Check();
  if (sampled_rows < 1)
    throw InvalidArgument("MatcherOptions.sampled_rows must be >= 1, got " + std::to_string(sampled_rows));
  plane.Check();
  graph.Check();
  selection.Check();
  refine.Check();
}

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Input units per 8-bit level, as the segmenter scales its thresholds.
double IntensityScale(const ImageView& v, const SegmenterOptions& o) {
  const int input_max = o.input_max > 0 ? o.input_max : (v.type == PixelType::kU16 ? 65535 : 255);
  return input_max / 255.0;
}

// The right view's plane of a matched pair: a left point (x, y) with
// disparity d(x, y) = a x + b y + c is seen at xr = x - d, so in right
// coordinates x = (xr + b y + c) / (1 - a) and d = a x + b y + c.
Plane ToRightView(const Plane& p) {
  Plane r = p;
  const double k = 1.0 - p.a;
  if (std::abs(k) < 1e-6) {
    r.valid = false;
    return r;
  }
  r.a = p.a / k;
  r.b = p.b / k;
  r.c = p.c / k;
  return r;
}

}  // namespace

StereoMatcher::StereoMatcher(const MatcherOptions& options) : options_(options) { options_.Check(); }

MatchResult StereoMatcher::Compute(const ImageView& left, const ImageView& right) const {
  const auto t0 = Clock::now();
  CheckInputImage(left, "left");
  CheckInputImage(right, "right");
  CheckSameShape(left, right, "left", "right");
  const MatcherOptions& o = options_;
  const int width = left.width, height = left.height;
  MatchResult result;

  // 1. Segment both views (in parallel).
  SegmenterOptions so = o.segmenter;
  const double area = static_cast<double>(width) * static_cast<double>(height);
  so.min_segment_area = std::max<std::int64_t>(so.min_segment_area,
                                               static_cast<std::int64_t>(std::ceil(o.min_segment_fraction * area)));
  SegmenterOptions so_left = so, so_right = so;
  so_left.keep_spans = true;  // the painter needs the left spans
  // The right spans: for the sampled rows, the LR check or the labels.
  so_right.keep_spans = o.correspondence == MatcherOptions::Correspondence::kScanline || o.lr_check || o.keep_labels;
  Segmentation seg_left, seg_right;
  if (o.threads >= 2) {
    std::exception_ptr err;
    std::thread th([&] {
      try {
        seg_right = SegmentImage(right, so_right);
      } catch (...) {
        err = std::current_exception();
      }
    });
    seg_left = SegmentImage(left, so_left);
    th.join();
    if (err) std::rethrow_exception(err);
  } else {
    seg_left = SegmentImage(left, so_left);
    seg_right = SegmentImage(right, so_right);
  }
  const std::vector<Segment>& ls = seg_left.segments;
  const std::vector<Segment>& rs = seg_right.segments;
  const auto t1 = Clock::now();

  // 2-3. Correspondence and planes per left segment.
  const double iscale = IntensityScale(left, so);
  std::vector<Plane> planes(ls.size());
  std::vector<bool> reliable(ls.size(), false);
  std::vector<SegmentMatch> matches;
  MatchStats mstats;
  Clock::time_point t2, t3;
  if (o.correspondence == MatcherOptions::Correspondence::kScanline) {
    const int stride = std::max(1, (height + o.sampled_rows - 1) / o.sampled_rows);
    const int first = (height - 1 - (height - 1) / stride * stride) / 2;  // centre the sampled rows
    const std::vector<SampledRow> lrows = ExtractSampledRows(ls, left, stride, first, iscale, o.merge_small_runs);
    std::vector<SampledRow> rrows = ExtractSampledRows(rs, right, stride, first, iscale, o.merge_small_runs);
    if (o.normalise_colours) MatchColourStatistics(lrows, &rrows);
    ScanlineOptions sco = o.scanline;
    sco.min_disparity = o.min_disparity;
    sco.max_disparity = o.max_disparity;
    ScanlineStats sst;
    const auto edge_matches = MatchScanlines(lrows, rrows, sco, &sst);
    t2 = Clock::now();
    SegmentPlanes sp = FitSegmentPlanes(lrows, edge_matches, ls.size(), o.segment_planes, o.plane);
    planes = std::move(sp.planes);
    reliable = std::move(sp.reliable);
    mstats.left_segments = static_cast<std::int64_t>(ls.size());
    mstats.pairs_evaluated = sst.cells;
    for (std::size_t i = 0; i < ls.size(); ++i) {
      if (sp.points[i] > 0) ++mstats.matched;
      if (!ls[i].small) ++mstats.matchable;
    }
    matches.resize(ls.size());
    for (std::size_t i = 0; i < ls.size(); ++i) matches[i].left = static_cast<std::int32_t>(i);
    t3 = Clock::now();
  } else {
    SegmentMatcherOptions mo = o.matching;
    mo.min_disparity = o.min_disparity;
    mo.max_disparity = o.max_disparity;
    mo.intensity_scale = iscale;
    mo.image_width = width;
    matches = MatchSegments(ls, rs, height, mo, o.threads, &mstats);
    t2 = Clock::now();
    for (std::size_t i = 0; i < ls.size(); ++i) {
      const SegmentMatch& m = matches[i];
      if (m.right < 0) continue;
      const Segment& r = rs[static_cast<std::size_t>(m.right)];
      Plane init;
      init.valid = true;
      init.b = m.eval.slope_y;
      init.c = m.eval.disparity - m.eval.slope_y * ls[i].cy();
      planes[i] = FitPlane(EdgeCorrespondences(ls[i], r, m.eval), o.plane, &init);
      reliable[i] = planes[i].valid && planes[i].inliers >= o.min_plane_inliers && m.cost <= o.max_match_cost &&
                    (m.unique || !o.require_unique) && (m.mutual || !o.require_mutual);
    }
    t3 = Clock::now();
  }

  // 4. Fill from reliable neighbours over the adjacency graph.
  SegmentGraphOptions go = o.graph;
  go.intensity_scale = iscale;
  SegmentGraph graph(ls, go);
  FillResult fill = FillPlanes(graph, ls, planes, reliable, go);
  const auto t4a = Clock::now();
  if (o.selection.passes > 0) {
    PlaneSelectorOptions pso = o.selection;
    pso.min_disparity = o.min_disparity;
    pso.max_disparity = std::isfinite(o.max_disparity) ? o.max_disparity : 1e30;
    SelectPlanes(left, right, ls, graph, reliable, pso, &fill.planes);
  }
  const auto t4 = Clock::now();

  // 5. Dense disparity and confidence.
  RasterOptions ro;
  ro.min_disparity = o.min_disparity;
  ro.max_disparity = o.max_disparity;
  result.disparity = PaintDisparity(ls, fill.planes, width, height, ro);
  if (o.keep_confidence) {
    std::vector<float> conf(ls.size(), 0.0f);
    for (std::size_t i = 0; i < ls.size(); ++i) {
      if (!fill.planes[i].valid) continue;
      // Own plane: high; filled: decays with the path cost to its source.
      conf[i] = reliable[i] ? 1.0f : static_cast<float>(0.5 / (1.0 + fill.cost[i] / 20.0));
    }
    result.confidence = PaintSegmentValues(ls, conf, width, height, 0.0f);
  }
  if (o.keep_labels) {
    result.labels = PaintLabels(ls, width, height);
    result.right_labels = PaintLabels(rs, width, height);
  }
  const auto t5 = Clock::now();

  // 6. Optional census refinement around the planes.
  if (o.refinement) {
    RefinerOptions fo = o.refine;
    fo.min_disparity = o.min_disparity;
    fo.max_disparity = o.max_disparity;
    RefinerStats rst;
    result.disparity = RefineDisparity(left, right, result.disparity, fo, &rst);
    result.stats.refined_pixels = rst.refined;
  }
  const auto t5r = Clock::now();

  // 7. Optional left-right check against the right view's map painted from
  //    the mutually matched reliable planes.
  if (o.lr_check) {
    std::vector<Plane> right_planes(rs.size());
    for (std::size_t i = 0; i < ls.size(); ++i)
      if (reliable[i] && matches[i].mutual)
        right_planes[static_cast<std::size_t>(matches[i].right)] = ToRightView(planes[i]);
    RasterOptions rro = ro;
    DisparityImage rmap = PaintDisparity(rs, right_planes, width, height, rro);
    for (int y = 0; y < height; ++y) {
      float* d = result.disparity.row(y);
      float* c = result.confidence.empty() ? nullptr : result.confidence.row(y);
      const float* rr = rmap.row(y);
      for (int x = 0; x < width; ++x) {
        if (!std::isfinite(d[x])) continue;
        const int xr = static_cast<int>(std::lround(static_cast<float>(x) - d[x]));
        if (xr < 0 || xr >= width) continue;  // outside the right view: nothing to check against
        if (std::isfinite(rr[xr]) && std::abs(rr[xr] - d[x]) > o.lr_tolerance) {
          d[x] = std::numeric_limits<float>::infinity();
          if (c) c[x] = 0.0f;
        }
      }
    }
  }
  const auto t6 = Clock::now();

  result.planes = std::move(fill.planes);
  result.plane_source = std::move(fill.source);
  result.matches = std::move(matches);
  MatchTimings& tm = result.timings;
  tm.segmentation = Ms(t0, t1);
  tm.matching = Ms(t1, t2);
  tm.planes = Ms(t2, t3);
  tm.graph = Ms(t3, t4a);
  tm.selection = Ms(t4a, t4);
  tm.painting = Ms(t4, t5);
  tm.refinement = Ms(t5, t5r);
  tm.lr_check = Ms(t5r, t6);
  tm.total = Ms(t0, t6);
  MatcherStats& st = result.stats;
  st.left_segments = static_cast<std::int64_t>(ls.size());
  st.right_segments = static_cast<std::int64_t>(rs.size());
  st.matchable = mstats.matchable;
  st.matched = mstats.matched;
  st.pairs_evaluated = mstats.pairs_evaluated;
  st.min_segment_area = so.min_segment_area;
  for (std::size_t i = 0; i < ls.size(); ++i) {
    if (reliable[i]) ++st.reliable;
    else if (result.planes[i].valid) ++st.filled;
    else ++st.unfilled;
  }
  return result;
}

}  // namespace segstereo
