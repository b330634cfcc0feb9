#include "segstereo/stereo_matcher.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include "segstereo/census.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/segment_groups.hpp"
#include "segstereo/span_table.hpp"
#include "mapped_array.hpp"
#include "parallel.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace segstereo {

SegmenterOptions MatcherSegmenterOptions() {
  SegmenterOptions o;
  o.colour = true;
  o.run_threshold = 8;
  o.step_threshold = 4;
  o.link_threshold = 3;
  o.min_segment_area = 8;
  return o;
}

MatcherOptions PresetMatcherOptions(MatcherPreset preset) {
  MatcherOptions o;
  switch (preset) {
    case MatcherPreset::kAccurate:
      break;
    case MatcherPreset::kFast:
      o.segmenter.colour = false;
      break;
    default:
      throw InvalidArgument("PresetMatcherOptions: unknown preset " + std::to_string(static_cast<int>(preset)));
  }
  return o;
}

MatcherPreset ParseMatcherPreset(const std::string& name) {
  if (name == "accurate") return MatcherPreset::kAccurate;
  if (name == "fast") return MatcherPreset::kFast;
  throw InvalidArgument("matcher preset must be 'accurate' or 'fast', got '" + name + "'");
}

const char* MatcherPresetName(MatcherPreset preset) {
  switch (preset) {
    case MatcherPreset::kAccurate:
      return "accurate";
    case MatcherPreset::kFast:
      return "fast";
  }
  return "unknown";
}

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
  if (threads < 1 || threads > kMaxThreads)
    throw InvalidArgument("MatcherOptions.threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                          std::to_string(threads));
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
  if (!(min_run_fraction >= 0 && min_run_fraction <= 0.1))
    throw InvalidArgument("MatcherOptions.min_run_fraction must be in [0, 0.1], got " + std::to_string(min_run_fraction));
  if (sampled_rows < 1)
    throw InvalidArgument("MatcherOptions.sampled_rows must be >= 1, got " + std::to_string(sampled_rows));
  plane.Check();
  graph.Check();
  selection.Check();
  smoothing.Check();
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

// Runs of the sampled rows relabelled with their group; consecutive runs of
// one group merge (the edge between them is inside the group).
void RelabelRuns(const std::vector<std::int32_t>& group_of, std::vector<SampledRow>* rows) {
  for (SampledRow& row : *rows) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < row.runs.size(); ++k) {
      RowRun r = row.runs[k];
      r.segment = group_of[static_cast<std::size_t>(r.segment)];
      if (w > 0 && row.runs[w - 1].segment == r.segment) {
        RowRun& prev = row.runs[w - 1];
        // Length-weighted colour of the merged run; the census of its right
        // boundary is the later run's.
        const double a = prev.x1 - prev.x0, b = r.x1 - r.x0;
        for (std::size_t c = 0; c < 3; ++c)
          prev.colour[c] = static_cast<float>((a * prev.colour[c] + b * r.colour[c]) / (a + b));
        prev.x1 = r.x1;
        prev.right = r.right;
        prev.edge_census = r.edge_census;
      } else {
        row.runs[w++] = r;
      }
    }
    row.runs.resize(w);
  }
}

// Runs shorter than min_len pixels join the adjacent run closer in colour
// (its group and colour win): texture specks stop being edges, and the number
// of edges per row follows the scene at any resolution (min_len scales with
// the width).
void AbsorbShortRuns(double min_len, std::vector<SampledRow>* rows) {
  if (min_len <= 1) return;
  auto dist = [](const RowRun& a, const RowRun& b) {
    double d = 0;
    for (std::size_t c = 0; c < 3; ++c) d += std::abs(static_cast<double>(a.colour[c]) - b.colour[c]);
    return d;
  };
  for (SampledRow& row : *rows) {
    std::vector<RowRun>& runs = row.runs;
    std::size_t w = 0;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      RowRun r = runs[k];
      const bool short_run = r.x1 - r.x0 < min_len;  // pixels
      const bool has_prev = w > 0, has_next = k + 1 < runs.size();
      if (short_run && has_prev && (!has_next || dist(r, runs[w - 1]) <= dist(r, runs[k + 1]))) {
        runs[w - 1].x1 = r.x1;  // the previous run absorbs it
        runs[w - 1].right = r.right;
        runs[w - 1].edge_census = r.edge_census;
      } else if (short_run && has_next) {
        runs[k + 1].x0 = r.x0;  // the next run absorbs it
        runs[k + 1].left = r.left;
      } else {
        runs[w++] = r;
      }
      // Absorbing can join two runs of one group: merge them.
      if (w >= 2 && runs[w - 1].segment == runs[w - 2].segment) {
        runs[w - 2].x1 = runs[w - 1].x1;
        runs[w - 2].right = runs[w - 1].right;
        runs[w - 2].edge_census = runs[w - 1].edge_census;
        --w;
      }
    }
    runs.resize(w);
  }
}

// Planes per unit and whether they are reliable: the output of the
// correspondence stage, whichever strategy produced it.
struct UnitPlanes {
  std::vector<Plane> planes;
  std::vector<bool> reliable;
};

// Invalidates left pixels whose right-view correspondence has a different
// disparity (right map: right-view reference, +inf unknown).
void LeftRightCheck(const DisparityImage& rmap, double tolerance, DisparityImage* disparity,
                    Image<float>* confidence) {
  const int width = disparity->width(), height = disparity->height();
  for (int y = 0; y < height; ++y) {
    float* d = disparity->row(y);
    float* c = confidence->empty() ? nullptr : confidence->row(y);
    const float* rr = rmap.row(y);
    for (int x = 0; x < width; ++x) {
      if (!std::isfinite(d[x])) continue;
      const int xr = static_cast<int>(std::lround(static_cast<float>(x) - d[x]));
      if (xr < 0 || xr >= width) continue;  // outside the right view: nothing to check against
      if (!(std::abs(rr[xr] - d[x]) <= tolerance)) {  // also when the right view has no value
        d[x] = std::numeric_limits<float>::infinity();
        if (c) c[x] = 0.0f;
      }
    }
  }
}

// A horizontally mirrored copy of a view (any type, channels kept).
struct Mirrored {
  std::vector<std::uint8_t> bytes;
  ImageView view;
};

Mirrored Mirror(const ImageView& v) {
  Mirrored m;
  const std::size_t px = static_cast<std::size_t>(v.channels) * BytesPerSample(v.type);
  const std::size_t row = px * static_cast<std::size_t>(v.width);
  m.bytes.resize(row * static_cast<std::size_t>(v.height));
  for (int y = 0; y < v.height; ++y) {
    const std::uint8_t* src = v.data + static_cast<std::ptrdiff_t>(y) * v.stride;
    std::uint8_t* dst = m.bytes.data() + row * static_cast<std::size_t>(y);
    for (int x = 0; x < v.width; ++x)
      std::copy(src + px * static_cast<std::size_t>(x), src + px * static_cast<std::size_t>(x + 1),
                dst + px * static_cast<std::size_t>(v.width - 1 - x));
  }
  m.view = ImageView(m.bytes.data(), v.width, v.height, v.channels, v.type, static_cast<std::ptrdiff_t>(row));
  return m;
}

}  // namespace

struct StereoMatcher::Workspace {
  std::shared_ptr<BlockPool> pool = std::make_shared<BlockPool>();  // images painted from it hold it
  // Segment records of the streamed views in the last call.
  std::atomic<std::size_t> left_descriptors{0}, right_summaries{0};
};

StereoMatcher::StereoMatcher(const MatcherOptions& options, bool keep_buffers)
    : options_(options), ws_(keep_buffers ? std::make_shared<Workspace>() : nullptr) {
  options_.Check();
}

StereoMatcher::~StereoMatcher() = default;

StereoMatcher& StereoMatcher::operator=(const StereoMatcher& o) {
  if (this != &o) {
    options_ = o.options_;
    ws_ = o.ws_ ? std::make_shared<Workspace>() : nullptr;
  }
  return *this;
}

std::size_t StereoMatcher::kept_bytes() const { return ws_ ? ws_->pool->kept_bytes() : 0; }

void StereoMatcher::ReleaseBuffers() {
  if (ws_) ws_->pool->Clear();
}

namespace {

// Float views become uint16 copies (FloatToU16: the stages take 8- or 16-bit
// samples); the pair is checked as one first, so that a float view beside
// an integer one is a type mismatch, not a conversion.
struct FloatInputs {
  Image<std::uint16_t> left, right;
  FloatInputs(const ImageView& l, const ImageView& r) {
    CheckSameShape(l, r, "left", "right");
    left = FloatToU16(l, "left");
    right = FloatToU16(r, "right");
  }
};

bool AnyFloat(const ImageView& l, const ImageView& r) {
  return l.type == PixelType::kF32 || r.type == PixelType::kF32;
}

}  // namespace

MatchResult StereoMatcher::Compute(const ImageView& left, const ImageView& right) const {
  MatchResult result;
  if (AnyFloat(left, right)) {
    const FloatInputs in(left, right);
    Run(in.left.view(), in.right.view(), result);
    return result;
  }
  Run(left, right, result);
  return result;
}

void StereoMatcher::Compute(const ImageView& left, const ImageView& right, MatchResult* out) const {
  if (out == nullptr) throw InvalidArgument("StereoMatcher::Compute: result is null");
  if (AnyFloat(left, right)) {
    const FloatInputs in(left, right);  // throws before *out is touched
    Compute(in.left.view(), in.right.view(), out);
    return;
  }
  CheckInputImage(left, "left");  // before *out is touched (Run checks again: cheap)
  CheckInputImage(right, "right");
  CheckSameShape(left, right, "left", "right");
  MatchResult result;
  result.disparity = std::move(out->disparity);  // painted into when large enough
  try {
    Run(left, right, result);
  } catch (...) {
    out->disparity = std::move(result.disparity);
    throw;
  }
  *out = std::move(result);
}

void StereoMatcher::Run(const ImageView& left, const ImageView& right, MatchResult& result) const {
  const auto t0 = Clock::now();
  CheckInputImage(left, "left");
  CheckInputImage(right, "right");
  CheckSameShape(left, right, "left", "right");
  const MatcherOptions& o = options_;
  const int width = left.width, height = left.height;
  const bool scanline = o.correspondence == MatcherOptions::Correspondence::kScanline;
  BlockPool* const pool = ws_ ? ws_->pool.get() : nullptr;  // working buffers kept between calls, or null
  // The census image and the disparity are the same size, and the census is
  // freed before painting: the disparity takes its block (one block of fresh
  // pages a call instead of two). Without kept buffers the block passes
  // through a pool of its own, which lives on in the disparity's allocator
  // and unmaps the block when the caller frees the disparity.
  const std::shared_ptr<BlockPool> handoff = ws_ ? ws_->pool : std::make_shared<BlockPool>(1);
  // Segment records of a streamed view: room for about as many as the last
  // call had (an eighth more), and this call's count for the next.
  using Count = std::atomic<std::size_t> Workspace::*;
  auto reserve = [&](Count last) -> std::size_t {
    const std::size_t n = ws_ ? (ws_.get()->*last).load(std::memory_order_relaxed) : 0;
    return n + n / 8;
  };
  auto remember = [&](Count last, std::size_t n) {
    if (ws_) (ws_.get()->*last).store(n, std::memory_order_relaxed);
  };

  // 1. Segment both views (in parallel).
  SegmenterOptions so = o.segmenter;
  const double area = static_cast<double>(width) * static_cast<double>(height);
  so.min_segment_area = std::max<std::int64_t>(so.min_segment_area,
                                               static_cast<std::int64_t>(std::ceil(o.min_segment_fraction * area)));
  SegmenterOptions so_left, so_right;
  // The scanline path never reads the edge samples (they serve the
  // descriptor path): none (time and memory).
  if (scanline) so.edge_samples = 0;
  // Nothing in the matcher reads the sums of squares (time: the run
  // detector's per-pixel stores).
  so.second_moments = false;
  so_left = so_right = so;
  so_left.keep_spans = true;  // the painter needs the left spans
  so_right.keep_spans = true;  // sampled rows (streamed), or the descriptor path's right labels
  // The scanline path needs of the right view only its groups and its runs on
  // the sampled rows: it consumes the segments as they close and keeps no
  // Segment (memory), unless its labels are asked for.
  const bool stream_right = scanline && !o.keep_labels;
  // Of the left view the scanline path needs its groups, its runs on the
  // sampled rows and every segment's spans (a SpanTable, for selection and
  // painting): it is streamed too, unless its labels are asked for.
  const bool stream_left = stream_right;

  // 1-2. Segment both views and group small segments, one view per thread.
  const std::int64_t group_area = scanline && o.group_small ? so.min_segment_area : 0;
  const double iscale = IntensityScale(left, so);
  const std::vector<std::int32_t> sampled = SampledRowPositions(height, o.sampled_rows);
  const double min_run = o.min_run_fraction * width;  // not rounded: the same fraction at every width
  Segmentation seg_left, seg_right;
  SegmentGroups lg;
  SpanTable left_spans;  // what selection and painting read of the left segments
  std::vector<SampledRow> lrows, rrows;
  std::int64_t right_segments = 0;
  double seg_ms[2] = {0, 0};  // per view
  // Set once the streamed left view's sampled runs are collected.
  std::promise<void> left_rows_ready;
  // The right view's census for the plane selection. With census_ahead and
  // two threads the side that ends first (which one varies from call to
  // call) computes bands of it until the other is done; the selection
  // computes the rest.
  std::unique_ptr<CensusImage32> right_census;
  std::atomic<bool> left_done{false}, right_done{false};
  struct SetOnExit {  // also when a side fails: the other must not wait for it
    std::atomic<bool>* flag;
    ~SetOnExit() { flag->store(true, std::memory_order_release); }
  };
  auto census_ahead = [&](const std::atomic<bool>& other_done) {
    if (right_census)
      while (!other_done.load(std::memory_order_acquire) && right_census->ComputeNext()) {
      }
  };
  if (o.census_ahead && stream_right && o.threads >= 2 && o.selection.passes > 0)
    right_census = std::make_unique<CensusImage32>(right, NamedCensus(o.selection.pattern), 16, handoff.get());
  // A view segmented as a stream: its runs on the sampled rows and its
  // adjacency are collected as each segment closes, and per_segment keeps
  // what else the caller needs of it; no Segment is kept.
  auto stream_view = [&](const ImageView& v, const SegmenterOptions& vo, std::vector<SampledRow>* rows,
                         std::vector<std::pair<std::int32_t, std::int32_t>>* adjacency, const auto& per_segment) {
    *rows = MakeSampledRows(sampled);
    LineSegmenter segmenter(v.width, v.channels, v.type, vo, v.height);
    segmenter.SetCallback([&](Segment&& s) {
      CollectSampledRuns(s, false, rows);
      for (std::int32_t nb : s.earlier_neighbours) adjacency->emplace_back(nb, s.id);
      per_segment(s);
    });
    segmenter.PushRows(v);
    segmenter.Finish();
  };
  detail::RunPair(
      o.threads >= 2,
      [&] {
        const SetOnExit done{&left_done};
        const auto a0 = Clock::now();
        if (stream_left) {
          // As each segment closes: its spans into the table, its runs on the
          // sampled rows, its adjacency, and its descriptor without vectors
          // (a Segment with its three heap blocks is never kept).
          // Mapped pages grown in place (mapped_array.hpp): a doubling
          // vector's left-behind blocks raised the peak RSS.
          {
            detail::MappedArray<SegmentDescriptor> descriptors(pool, reserve(&Workspace::left_descriptors));
            std::vector<std::pair<std::int32_t, std::int32_t>> adjacency;
            try {
              stream_view(left, so_left, &lrows, &adjacency, [&](const Segment& s) {
                AppendSpans(s, &left_spans);
                descriptors.push_back(DescriptorOf(s));
              });
            } catch (...) {
              left_rows_ready.set_exception(std::current_exception());  // the right side must not wait
              throw;
            }
            left_rows_ready.set_value();  // lrows is the right side's now (below)
            seg_ms[0] = Ms(a0, Clock::now());
            remember(&Workspace::left_descriptors, descriptors.size());
            lg = GroupSmallSegments(descriptors.data(), descriptors.size(), std::move(adjacency), group_area,
                                    /*describe=*/true, pool);
          }  // the descriptors are freed here, before any census below
          census_ahead(right_done);
          return;
        }
        seg_left = SegmentImage(left, so_left);
        const auto a1 = Clock::now();
        lg = GroupSmallSegments(seg_left.segments, group_area);
        if (scanline) {
          lrows = ExtractSampledRows(seg_left.segments, left, sampled, iscale);
          RelabelRuns(lg.group_of, &lrows);
          AbsorbShortRuns(min_run, &lrows);
        }
        left_spans = MakeSpanTable(seg_left.segments);
        seg_ms[0] = Ms(a0, a1);
      },
      [&] {
        const SetOnExit done{&right_done};
        const auto b0 = Clock::now();
        if (stream_right) {
          const auto b1 = [&] {  // the summaries are freed at the end of this
            // Mapped pages grown in place, as the left view's descriptors.
            detail::MappedArray<SegmentSummary> summaries(pool, reserve(&Workspace::right_summaries));
            std::vector<std::pair<std::int32_t, std::int32_t>> adjacency;
            stream_view(right, so_right, &rrows, &adjacency,
                        [&](const Segment& s) { summaries.push_back(Summarise(s)); });
            right_segments = static_cast<std::int64_t>(summaries.size());
            remember(&Workspace::right_summaries, summaries.size());
            const auto t = Clock::now();
            FinishSampledRows(right, iscale, false, &rrows);
            RelabelRuns(GroupMembership(summaries.data(), summaries.size(), std::move(adjacency), group_area, pool),
                        &rrows);
            return t;
          }();
          AbsorbShortRuns(min_run, &rrows);
          seg_ms[1] = Ms(b0, b1);
          // The left view's sampled rows are measured here, while the left
          // side groups its segments (the left side has more to do).
          left_rows_ready.get_future().get();
          FinishSampledRows(left, iscale, false, &lrows);
          census_ahead(left_done);
          return;
        }
        seg_right = SegmentImage(right, so_right);
        right_segments = static_cast<std::int64_t>(seg_right.segments.size());
        const auto b1 = Clock::now();
        if (scanline) {
          rrows = ExtractSampledRows(seg_right.segments, right, sampled, iscale);
          RelabelRuns(GroupSmallSegments(seg_right.segments, group_area, /*describe=*/false).group_of, &rrows);
          AbsorbShortRuns(min_run, &rrows);
        }
        seg_ms[1] = Ms(b0, b1);
      });
  if (stream_left) {  // the left rows measured (right side) and the groups made (left side)
    RelabelRuns(lg.group_of, &lrows);
    AbsorbShortRuns(min_run, &lrows);
  }
  const std::vector<Segment>& ls = seg_left.segments;
  const std::vector<Segment>& rs = seg_right.segments;  // empty when streamed
  const std::size_t nu = lg.groups.size();
  UnitPlanes up{std::vector<Plane>(nu), std::vector<bool>(nu, false)};
  SegmentPlanes support;  // kScanline: edge points per unit
  std::vector<SegmentMatch> matches;
  MatchStats mstats;
  if (scanline) {
    if (o.normalise_colours) MatchColourStatistics(lrows, &rrows);
  }
  const auto t2 = Clock::now();

  // 3. Correspondence: planes per unit (group or segment).
  if (scanline) {
    ScanlineOptions sco = o.scanline;
    sco.min_disparity = o.min_disparity;
    sco.max_disparity = o.max_disparity;
    ScanlineStats sst;
    const auto edge_matches = MatchScanlines(lrows, rrows, sco, &sst, o.threads);
    support = FitSegmentPlanes(lrows, edge_matches, nu, o.segment_planes, o.plane);
    // The sampled rows are done with: freed now, their heap blocks serve the
    // graph and the fill below instead of new pages (peak memory).
    std::vector<SampledRow>().swap(lrows);
    std::vector<SampledRow>().swap(rrows);
    result.stats.sampled_rows = sst.rows;
    result.stats.left_edges = sst.left_edges;
    result.stats.right_edges = sst.right_edges;
    result.stats.plane_points = static_cast<std::int64_t>(support.point_data.size());
    up.planes = support.planes;
    up.reliable = support.reliable;
    mstats.pairs_evaluated = sst.cells;
    for (std::size_t g = 0; g < nu; ++g) {
      if (support.points[g] > 0) ++mstats.matched;
      if (!lg.groups[g].small) ++mstats.matchable;
    }
  } else {
    SegmentMatcherOptions mo = o.matching;
    mo.min_disparity = o.min_disparity;
    mo.max_disparity = o.max_disparity;
    mo.intensity_scale = iscale;
    mo.image_width = width;
    matches = MatchSegments(ls, rs, height, mo, o.threads, &mstats);
    for (std::size_t i = 0; i < ls.size(); ++i) {
      const SegmentMatch& m = matches[i];
      if (m.right < 0) continue;
      Plane init;
      init.valid = true;
      init.b = m.eval.slope_y;
      init.c = m.eval.disparity - m.eval.slope_y * ls[i].cy();
      up.planes[i] = FitPlane(EdgeCorrespondences(ls[i], rs[static_cast<std::size_t>(m.right)], m.eval), o.plane,
                              &init);
      up.reliable[i] = up.planes[i].valid && up.planes[i].inliers >= o.min_plane_inliers &&
                       m.cost <= o.max_match_cost && (m.unique || !o.require_unique) &&
                       (m.mutual || !o.require_mutual);
    }
  }
  const auto t3 = Clock::now();

  // 4. Fill over the units' adjacency graph, then plane selection on it.
  SegmentGraphOptions go = o.graph;
  go.intensity_scale = iscale;
  SegmentGraph graph(lg.groups, go);
  result.stats.graph_edges = graph.edge_count();
  FillResult fill = FillPlanes(graph, lg.groups, up.planes, up.reliable, go);
  const auto t4 = Clock::now();
#if defined(__GLIBC__)
  // The heap's free pages back to the system before the selection's peak
  // (MatcherOptions::trim_heap).
  if (o.trim_heap && !ws_ && o.selection.passes > 0) malloc_trim(0);
#endif
  if (o.selection.passes > 0) {
    PlaneSelectorOptions pso = o.selection;
    pso.min_disparity = o.min_disparity;
    pso.max_disparity = std::isfinite(o.max_disparity) ? o.max_disparity : 1e30;
    PlaneSelectorStats pss;
    // The right view's census, computed by the selection's threads in bands
    // (here rather than in SelectPlanes: its block comes from the pool),
    // unless census_ahead began it while the views were grouped (above).
    if (!right_census)
      right_census = std::make_unique<CensusImage32>(right, NamedCensus(o.selection.pattern), 8 * o.threads,
                                                     handoff.get());
    // The scanline path's own fits (support.planes), reliable or not; the
    // descriptor path keeps only the matched segments' planes (up.planes).
    SelectPlanes(left, right, left_spans, lg, graph, up.reliable, pso, &fill.planes, &pss, o.threads,
                 right_census.get(), scanline ? &support.planes : nullptr);
    right_census.reset();  // before painting allocates the output
    result.stats.selection_evaluations = pss.evaluations;
  }
  if (scanline && o.smoothing.passes > 0) SmoothPlanes(lg.groups, graph, support, o.smoothing, o.plane, &fill.planes);
  const auto t5 = Clock::now();

  // 5. Dense disparity: each segment painted with its group's plane (the
  //    result's planes per segment are made at the end, once the working
  //    data is freed).
  const std::size_t nl = left_spans.size();  // left segments
  RasterOptions ro;
  ro.min_disparity = o.min_disparity;
  ro.max_disparity = o.max_disparity;
  // The census image's block, just given back (above); painting into the
  // caller's image instead, a call that keeps nothing unmaps it now.
  if (result.disparity.empty()) result.disparity = DisparityImage(PageAllocator<float>(handoff));
  else if (!ws_) handoff->Clear();
  PaintDisparity(left_spans, lg.group_of, fill.planes, width, height, ro, o.threads, &result.disparity);
  if (o.keep_confidence) {
    std::vector<float> conf(nl, 0.0f);
    for (std::size_t i = 0; i < nl; ++i) {
      const std::size_t g = static_cast<std::size_t>(lg.group_of[i]);
      if (!fill.planes[g].valid) continue;
      // Own plane: high; filled: decays with the path cost to its source.
      conf[i] = up.reliable[g] ? 1.0f : static_cast<float>(0.5 / (1.0 + fill.cost[g] / 20.0));
    }
    result.confidence = PaintSegmentValues(left_spans, conf, width, height, 0.0f);
  }
  if (o.keep_labels) {
    result.labels = PaintLabels(ls, width, height);
    result.right_labels = PaintLabels(rs, width, height);
  }
  // Nothing below reads the spans, the graph or the edge points: their heap
  // blocks serve the result's per-segment arrays instead (peak memory).
  left_spans = SpanTable();
  { SegmentGraph freed = std::move(graph); }
  { SegmentPlanes freed = std::move(support); }
  const auto t6 = Clock::now();

  // 6. Optional census refinement around the planes.
  if (o.refinement) {
    RefinerOptions fo = o.refine;
    fo.min_disparity = o.min_disparity;
    fo.max_disparity = o.max_disparity;
    RefinerStats rst;
    result.disparity = RefineDisparity(left, right, result.disparity, fo, &rst);
    result.stats.refined_pixels = rst.refined;
  }
  const auto t7 = Clock::now();

  // 7. Optional left-right check. Mirroring both views and swapping them
  //    turns the right view into a left reference with positive disparities,
  //    so the same pipeline gives the right view's map (mirrored back).
  if (o.lr_check) {
    MatcherOptions ro_opts = o;
    ro_opts.lr_check = false;
    ro_opts.keep_labels = ro_opts.keep_confidence = false;
    const Mirrored ml = Mirror(left), mr = Mirror(right);
    const DisparityImage mirrored = StereoMatcher(ro_opts).Compute(mr.view, ml.view).disparity;
    DisparityImage rmap(width, height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) rmap.at(x, y) = mirrored.at(width - 1 - x, y);
    LeftRightCheck(rmap, o.lr_tolerance, &result.disparity, &result.confidence);
  }
  const auto t8 = Clock::now();

  MatcherStats& st = result.stats;
  st.left_segments = static_cast<std::int64_t>(nl);
  st.right_segments = right_segments;
  st.left_groups = static_cast<std::int64_t>(nu);
  st.matchable = mstats.matchable;
  st.matched = mstats.matched;
  st.pairs_evaluated = mstats.pairs_evaluated;
  st.min_segment_area = so.min_segment_area;
  for (std::size_t g = 0; g < nu; ++g) {
    if (up.reliable[g]) ++st.reliable;
    else if (fill.planes[g].valid) ++st.filled;
    else ++st.unfilled;
  }
  result.group = lg.group_of;
  result.reliable.resize(nl);
  result.plane_source.resize(nl);
  for (std::size_t i = 0; i < nl; ++i) {
    const std::size_t g = static_cast<std::size_t>(lg.group_of[i]);
    result.reliable[i] = up.reliable[g];
    result.plane_source[i] = fill.source[g];
  }
  result.planes.resize(nl);
  for (std::size_t i = 0; i < nl; ++i) result.planes[i] = fill.planes[static_cast<std::size_t>(lg.group_of[i])];
  result.matches = std::move(matches);
  MatchTimings& tm = result.timings;
  // With two threads the views run side by side: the longer view's time.
  tm.segmentation = o.threads >= 2 ? std::max(seg_ms[0], seg_ms[1]) : seg_ms[0] + seg_ms[1];
  tm.grouping = Ms(t0, t2) - tm.segmentation;
  tm.matching = Ms(t2, t3);
  tm.graph = Ms(t3, t4);
  tm.selection = Ms(t4, t5);
  tm.painting = Ms(t5, t6);
  tm.refinement = Ms(t6, t7);
  tm.lr_check = Ms(t7, t8);
  tm.total = Ms(t0, t8);
}

}  // namespace segstereo
