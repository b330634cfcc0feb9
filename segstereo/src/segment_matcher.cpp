#include "segstereo/segment_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "segstereo/errors.hpp"
#include "parallel.hpp"

namespace segstereo {

void SegmentMatcherOptions::Check() const {
  auto fail = [](const std::string& field, const std::string& rule, double v) {
    throw InvalidArgument("SegmentMatcherOptions." + field + " must be " + rule + ", got " + std::to_string(v));
  };
  if (candidates < 1) fail("candidates", ">= 1", candidates);
  if (!std::isfinite(min_disparity)) fail("min_disparity", "finite", min_disparity);
  if (std::isnan(max_disparity) || max_disparity < min_disparity)
    throw InvalidArgument("SegmentMatcherOptions: max_disparity (" + std::to_string(max_disparity) +
                          ") must be >= min_disparity (" + std::to_string(min_disparity) + ")");
  if (!(disparity_slack >= 0)) fail("disparity_slack", ">= 0", disparity_slack);
  if (!(min_row_overlap > 0 && min_row_overlap <= 1)) fail("min_row_overlap", "in (0, 1]", min_row_overlap);
  if (!(max_height_ratio >= 1)) fail("max_height_ratio", ">= 1", max_height_ratio);
  if (!(max_area_ratio >= 1)) fail("max_area_ratio", ">= 1", max_area_ratio);
  if (!(max_colour_diff > 0)) fail("max_colour_diff", "> 0", max_colour_diff);
  if (!(intensity_scale > 0)) fail("intensity_scale", "> 0", intensity_scale);
  if (!(edge_tolerance > 0)) fail("edge_tolerance", "> 0", edge_tolerance);
  if (!(occlusion_penalty >= 0)) fail("occlusion_penalty", ">= 0", occlusion_penalty);
  if (!(slant_allowance >= 0)) fail("slant_allowance", ">= 0", slant_allowance);
  if (!(w_vertical >= 0)) fail("w_vertical", ">= 0", w_vertical);
  if (!(w_colour >= 0)) fail("w_colour", ">= 0", w_colour);
  if (!(w_area >= 0)) fail("w_area", ">= 0", w_area);
  if (!(uniqueness > 0 && uniqueness <= 1)) fail("uniqueness", "in (0, 1]", uniqueness);
  if (bands < 1) fail("bands", ">= 1", bands);
  if (image_width < 0) fail("image_width", ">= 0", image_width);
}

namespace {

// Shared sampled rows of two segments: both hold every row that is a multiple
// of their own stride, so the multiples of the larger stride are in both.
struct SharedRows {
  int n = 0;
  // Fixed small arrays would cap K; vectors reused per thread instead.
  std::vector<double> y, dl, dr, xl, xr;
  // Rows whose left (right) boundary is a real edge in both views, as
  // (y, displacement) lists for the robust lines.
  std::vector<double> yl, dlv, yr, drv;
  std::vector<char> okl, okr;
  void clear() {
    n = 0;
    for (auto* v : {&y, &dl, &dr, &xl, &xr, &yl, &dlv, &yr, &drv}) v->clear();
    okl.clear();
    okr.clear();
  }
};

void CollectSharedRows(const Segment& l, const Segment& r, int width, SharedRows* rows) {
  rows->clear();
  const int s = std::max(l.sample_stride, r.sample_stride);
  std::size_t i = 0, j = 0;
  while (i < l.edges.size() && j < r.edges.size()) {
    const EdgeSample& a = l.edges[i];
    const EdgeSample& b = r.edges[j];
    if (a.y < b.y) {
      ++i;
    } else if (b.y < a.y) {
      ++j;
    } else {
      if (a.y % s == 0) {
        const double dl = static_cast<double>(a.left) - b.left, dr = static_cast<double>(a.right) - b.right;
        const bool okl = a.x_left > 0 && b.x_left > 0;
        const bool okr = width <= 0 || (a.x_right < width - 1 && b.x_right < width - 1);
        rows->y.push_back(a.y);
        rows->dl.push_back(dl);
        rows->dr.push_back(dr);
        rows->xl.push_back(a.left);
        rows->xr.push_back(a.right);
        rows->okl.push_back(okl);
        rows->okr.push_back(okr);
        if (okl) {
          rows->yl.push_back(a.y);
          rows->dlv.push_back(dl);
        }
        if (okr) {
          rows->yr.push_back(a.y);
          rows->drv.push_back(dr);
        }
        ++rows->n;
      }
      ++i;
      ++j;
    }
  }
}

double Median(std::vector<double>& v) {
  const std::size_t n = v.size();
  const std::size_t m = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  double hi = v[m];
  if (n % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
  return 0.5 * (lo + hi);
}

struct Line {
  double intercept = 0, slope = 0, spread = 0;  // d(y) = intercept + slope * y
  double at(double y) const { return intercept + slope * y; }
};

// Robust line through (y_k, d_k): slope = median of slopes between rows half
// the sample apart (a linear-time Theil-Sen variant), intercept = median of
// the residual offsets; spread = mean residual truncated at tol.
Line RobustLine(const std::vector<double>& y, const std::vector<double>& d, double tol,
                std::vector<double>* scratch) {
  Line line;
  const int n = static_cast<int>(y.size());
  std::vector<double>& tmp = *scratch;
  if (n >= 4) {
    const int h = (n + 1) / 2;
    tmp.clear();
    for (int k = 0; k + h < n; ++k) tmp.push_back((d[k + h] - d[k]) / (y[k + h] - y[k]));
    line.slope = Median(tmp);
  }
  tmp.clear();
  for (int k = 0; k < n; ++k) tmp.push_back(d[k] - line.slope * y[k]);
  line.intercept = Median(tmp);
  double s = 0;
  for (int k = 0; k < n; ++k) s += std::min(std::abs(d[k] - line.at(y[k])), tol);
  line.spread = n ? s / n : tol;
  return line;
}

struct Scratch {
  SharedRows rows;
  std::vector<double> tmp;
};

PairEvaluation EvaluatePairImpl(const Segment& l, const Segment& r, const SegmentMatcherOptions& o,
                                Scratch* scratch) {
  PairEvaluation ev;
  const int hl = l.height(), hr = r.height();
  const int hmin = std::min(hl, hr), hmax = std::max(hl, hr);
  if (hmax > o.max_height_ratio * hmin) return ev;
  const double amin = static_cast<double>(std::min(l.area, r.area));
  const double amax = static_cast<double>(std::max(l.area, r.area));
  if (amax > o.max_area_ratio * amin) return ev;
  const int shared = std::min(l.y1, r.y1) - std::max(l.y0, r.y0) + 1;
  if (shared < o.min_row_overlap * hmin) return ev;
  const int channels = std::min(l.channels, r.channels);
  double colour = 0;
  for (int c = 0; c < channels; ++c) colour += std::abs(l.mean(c) - r.mean(c));
  colour /= channels * o.intensity_scale;
  if (colour > o.max_colour_diff) return ev;

  SharedRows& rows = scratch->rows;
  CollectSharedRows(l, r, o.image_width, &rows);
  const bool has_l = !rows.yl.empty(), has_r = !rows.yr.empty();
  if (!has_l && !has_r) return ev;
  const double tol = o.edge_tolerance;
  const double yc = l.cy();
  double edge;
  if (has_l && has_r) {
    const Line ll = RobustLine(rows.yl, rows.dlv, tol, &scratch->tmp);
    const Line lr = RobustLine(rows.yr, rows.drv, tol, &scratch->tmp);
    const double vl = ll.at(yc), vr = lr.at(yc);
    if (std::abs(vl - vr) <= tol + o.slant_allowance * l.width()) {
      // Both boundaries agree: the pair is seen whole in both views.
      edge = 0.5 * (ll.spread + lr.spread) + 0.25 * std::min(std::abs(vl - vr), tol);
      ev.disparity = 0.5 * (vl + vr);
      ev.slope_y = 0.5 * (ll.slope + lr.slope);
      ev.left_edge_used = ev.right_edge_used = true;
    } else {
      // At an occlusion the boundary next to the nearer surface moves with
      // it, so the smaller disparity belongs to the segment itself.
      const bool use_left = vl <= vr;
      const Line& own = use_left ? ll : lr;
      edge = own.spread + o.occlusion_penalty * tol;
      ev.disparity = use_left ? vl : vr;
      ev.slope_y = own.slope;
      ev.left_edge_used = use_left;
      ev.right_edge_used = !use_left;
    }
  } else {
    // Only one boundary is inside the frame: it alone decides, at the price
    // of the occlusion penalty (nothing confirms it).
    const Line one = has_l ? RobustLine(rows.yl, rows.dlv, tol, &scratch->tmp)
                           : RobustLine(rows.yr, rows.drv, tol, &scratch->tmp);
    edge = one.spread + o.occlusion_penalty * tol;
    ev.disparity = one.at(yc);
    ev.slope_y = one.slope;
    ev.left_edge_used = has_l;
    ev.right_edge_used = has_r;
  }
  if (ev.disparity < o.min_disparity - o.disparity_slack || ev.disparity > o.max_disparity + o.disparity_slack)
    return ev;
  const double vertical = std::min(1.0, (std::abs(l.y0 - r.y0) + std::abs(l.y1 - r.y1)) / static_cast<double>(hmin));
  ev.compatible = true;
  ev.rows = rows.n;
  ev.image_width = o.image_width;
  ev.cost = edge / tol + o.w_vertical * vertical + o.w_colour * colour / o.max_colour_diff +
            o.w_area * std::log(amax / amin);
  return ev;
}

// A right segment is a candidate for a left segment when it covers the left
// segment's anchor row (its centroid row).
int AnchorRow(const Segment& s) { return static_cast<int>(std::lround(s.cy())); }

// Candidate order: estimated disparity (centroid x difference) ascending,
// i.e. right centroid x descending, ties by larger id first.
bool CandidateBefore(const Segment& a, const Segment& b) {
  const double ax = a.cx(), bx = b.cx();
  if (ax != bx) return ax > bx;
  return a.id > b.id;
}

struct BestLeft {
  double cost = std::numeric_limits<double>::infinity();
  std::int32_t left = -1;
  void Offer(double c, std::int32_t id) {
    if (c < cost || (c == cost && id < left)) {
      cost = c;
      left = id;
    }
  }
};

// Shared by the fast and the reference path: picks best and second best
// among the evaluated candidates of one left segment.
struct Candidate {
  std::int32_t right;
  PairEvaluation eval;
};

SegmentMatch Select(std::int32_t left_id, const std::vector<Candidate>& evaluated, const SegmentMatcherOptions& o) {
  SegmentMatch m;
  m.left = left_id;
  m.evaluated = static_cast<std::int32_t>(evaluated.size());
  const Candidate* best = nullptr;
  for (const Candidate& c : evaluated)
    if (c.eval.compatible && (!best || c.eval.cost < best->eval.cost)) best = &c;
  if (!best) return m;
  double second = std::numeric_limits<double>::infinity();
  for (const Candidate& c : evaluated)
    if (c.eval.compatible && &c != best &&
        std::abs(c.eval.disparity - best->eval.disparity) > 2 * o.edge_tolerance)
      second = std::min(second, c.eval.cost);
  m.right = best->right;
  m.cost = static_cast<float>(best->eval.cost);
  m.second_cost = static_cast<float>(second);
  m.disparity = static_cast<float>(best->eval.disparity);
  m.unique = best->eval.cost < o.uniqueness * second;
  m.eval = best->eval;
  return m;
}

void MarkMutual(std::vector<SegmentMatch>* matches, const std::vector<BestLeft>& best_left) {
  for (SegmentMatch& m : *matches)
    m.mutual = m.right >= 0 && best_left[static_cast<std::size_t>(m.right)].left == m.left;
}

void FillStats(const std::vector<Segment>& left, const std::vector<SegmentMatch>& matches, MatchStats* stats) {
  if (!stats) return;
  *stats = MatchStats{};
  stats->left_segments = static_cast<std::int64_t>(left.size());
  for (const SegmentMatch& m : matches) {
    if (left[static_cast<std::size_t>(m.left)].small) continue;
    ++stats->matchable;
    stats->pairs_evaluated += m.evaluated;
    if (m.right >= 0) ++stats->matched;
    if (m.unique) ++stats->unique;
    if (m.mutual) ++stats->mutual;
  }
}

void CheckIds(const std::vector<Segment>& segs, const char* what) {
  for (std::size_t i = 0; i < segs.size(); ++i)
    if (segs[i].id != static_cast<std::int32_t>(i))
      throw InvalidArgument(std::string(what) + " segments must be indexed by id (segment " + std::to_string(i) +
                            " has id " + std::to_string(segs[i].id) + ")");
}

}  // namespace

PairEvaluation EvaluatePair(const Segment& left, const Segment& right, const SegmentMatcherOptions& options) {
  Scratch scratch;
  return EvaluatePairImpl(left, right, options, &scratch);
}

std::vector<DisparityPoint> EdgeCorrespondences(const Segment& left, const Segment& right,
                                                const PairEvaluation& eval) {
  SharedRows rows;
  CollectSharedRows(left, right, eval.image_width, &rows);
  std::vector<DisparityPoint> pts;
  pts.reserve(static_cast<std::size_t>(2 * rows.n));
  for (std::size_t k = 0; k < static_cast<std::size_t>(rows.n); ++k) {
    if (eval.left_edge_used && rows.okl[k]) pts.push_back({rows.xl[k], rows.y[k], rows.dl[k], 1.0});
    if (eval.right_edge_used && rows.okr[k]) pts.push_back({rows.xr[k], rows.y[k], rows.dr[k], 1.0});
  }
  return pts;
}

std::vector<SegmentMatch> MatchSegments(const std::vector<Segment>& left, const std::vector<Segment>& right,
                                        int image_height, const SegmentMatcherOptions& options, int threads,
                                        MatchStats* stats) {
  options.Check();
  if (image_height < 1) throw InvalidArgument("MatchSegments: image_height must be >= 1");
  if (threads < 1 || threads > kMaxThreads)
    throw InvalidArgument("MatchSegments: threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                          std::to_string(threads));
  CheckIds(left, "left");
  CheckIds(right, "right");

  // Band index of the matchable right segments, each band sorted by
  // candidate order reversed (ascending centroid x) for a binary search.
  const int bands = std::min(options.bands, image_height);
  const int band_h = (image_height + bands - 1) / bands;
  std::vector<std::vector<std::int32_t>> band_members(static_cast<std::size_t>(bands));
  for (const Segment& r : right) {
    if (r.small) continue;
    const int b0 = std::clamp(r.y0 / band_h, 0, bands - 1), b1 = std::clamp(r.y1 / band_h, 0, bands - 1);
    for (int b = b0; b <= b1; ++b) band_members[static_cast<std::size_t>(b)].push_back(r.id);
  }
  std::vector<std::vector<double>> band_cx(static_cast<std::size_t>(bands));
  for (int b = 0; b < bands; ++b) {
    auto& v = band_members[static_cast<std::size_t>(b)];
    std::sort(v.begin(), v.end(), [&](std::int32_t a, std::int32_t c) {
      return CandidateBefore(right[static_cast<std::size_t>(c)], right[static_cast<std::size_t>(a)]);
    });
    auto& cx = band_cx[static_cast<std::size_t>(b)];
    cx.reserve(v.size());
    for (std::int32_t id : v) cx.push_back(right[static_cast<std::size_t>(id)].cx());
  }

  std::vector<SegmentMatch> matches(left.size());
  const int nthreads = std::max(1, std::min(threads, static_cast<int>(left.size() / 256) + 1));
  std::vector<std::vector<BestLeft>> best_left(static_cast<std::size_t>(nthreads),
                                               std::vector<BestLeft>(right.size()));
  auto work = [&](int t, std::size_t begin, std::size_t end) {
    Scratch scratch;
    std::vector<Candidate> evaluated;
    std::vector<BestLeft>& bl = best_left[static_cast<std::size_t>(t)];
    for (std::size_t i = begin; i < end; ++i) {
      const Segment& l = left[i];
      evaluated.clear();
      if (!l.small) {
        const int anchor = AnchorRow(l);
        const int b = std::clamp(anchor / band_h, 0, bands - 1);
        const auto& members = band_members[static_cast<std::size_t>(b)];
        const auto& cx = band_cx[static_cast<std::size_t>(b)];
        // Largest right centroid x allowed by the minimum disparity.
        const double x_hi = l.cx() - (options.min_disparity - options.disparity_slack);
        const double x_lo = l.cx() - (options.max_disparity + options.disparity_slack);
        std::ptrdiff_t k = std::upper_bound(cx.begin(), cx.end(), x_hi) - cx.begin() - 1;
        for (; k >= 0 && static_cast<int>(evaluated.size()) < options.candidates; --k) {
          if (cx[static_cast<std::size_t>(k)] < x_lo) break;
          const Segment& r = right[static_cast<std::size_t>(members[static_cast<std::size_t>(k)])];
          if (r.y0 > anchor || r.y1 < anchor) continue;
          PairEvaluation ev = EvaluatePairImpl(l, r, options, &scratch);
          if (!ev.compatible) continue;  // only compatible segments count towards K
          bl[static_cast<std::size_t>(r.id)].Offer(ev.cost, l.id);
          evaluated.push_back({r.id, ev});
        }
      }
      matches[i] = Select(l.id, evaluated, options);
    }
  };
  if (nthreads == 1) {
    work(0, 0, left.size());
  } else {
    // (nthreads <= left.size(): ParallelFor makes exactly nthreads pieces.)
    detail::ParallelFor(nthreads, left.size(), [&](std::size_t begin, std::size_t end, std::size_t piece) {
      work(static_cast<int>(piece), begin, end);
    });
    // Deterministic reduction: (cost, left id) minimum is order independent.
    for (int t = 1; t < nthreads; ++t)
      for (std::size_t r = 0; r < right.size(); ++r)
        best_left[0][r].Offer(best_left[static_cast<std::size_t>(t)][r].cost, best_left[static_cast<std::size_t>(t)][r].left);
  }
  MarkMutual(&matches, best_left[0]);
  FillStats(left, matches, stats);
  return matches;
}

std::vector<SegmentMatch> MatchSegmentsReference(const std::vector<Segment>& left,
                                                 const std::vector<Segment>& right,
                                                 const SegmentMatcherOptions& options) {
  options.Check();
  CheckIds(left, "left");
  CheckIds(right, "right");
  std::vector<std::int32_t> order;
  for (const Segment& r : right)
    if (!r.small) order.push_back(r.id);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return CandidateBefore(right[static_cast<std::size_t>(a)], right[static_cast<std::size_t>(b)]);
  });
  std::vector<BestLeft> best_left(right.size());
  std::vector<SegmentMatch> matches;
  for (const Segment& l : left) {
    std::vector<Candidate> evaluated;
    if (!l.small) {
      const int anchor = AnchorRow(l);
      // The same bounds on the right centroid x as the fast path.
      const double x_hi = l.cx() - (options.min_disparity - options.disparity_slack);
      const double x_lo = l.cx() - (options.max_disparity + options.disparity_slack);
      for (std::int32_t id : order) {
        if (static_cast<int>(evaluated.size()) >= options.candidates) break;
        const Segment& r = right[static_cast<std::size_t>(id)];
        if (r.cx() > x_hi) continue;
        if (r.cx() < x_lo) break;
        if (r.y0 > anchor || r.y1 < anchor) continue;
        PairEvaluation ev = EvaluatePair(l, r, options);
        if (!ev.compatible) continue;
        best_left[static_cast<std::size_t>(id)].Offer(ev.cost, l.id);
        evaluated.push_back({id, ev});
      }
    }
    matches.push_back(Select(l.id, evaluated, options));
  }
  MarkMutual(&matches, best_left);
  return matches;
}

}  // namespace segstereo
