#include "segstereo/plane_selector.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

#include "segstereo/census.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/page_allocator.hpp"
#include "parallel.hpp"

namespace segstereo {

void PlaneSelectorOptions::Check() const {
  if (samples < 1) throw InvalidArgument("PlaneSelectorOptions.samples must be >= 1");
  if (max_samples < 1) throw InvalidArgument("PlaneSelectorOptions.max_samples must be >= 1");
  if (sample_area < 0) throw InvalidArgument("PlaneSelectorOptions.sample_area must be >= 0");
  if (passes < 0) throw InvalidArgument("PlaneSelectorOptions.passes must be >= 0");
  if (!(keep_ratio > 0 && keep_ratio <= 1)) throw InvalidArgument("PlaneSelectorOptions.keep_ratio must be in (0, 1]");
  if (!(outside_cost >= 0 && outside_cost <= 1))
    throw InvalidArgument("PlaneSelectorOptions.outside_cost must be in [0, 1]");
  if (!(max_disparity >= min_disparity)) throw InvalidArgument("PlaneSelectorOptions: max_disparity < min_disparity");
  if (!(refine_margin >= 0 && refine_margin < 1))
    throw InvalidArgument("PlaneSelectorOptions.refine_margin must be in [0, 1)");
  if (!(refine_step > 0 && refine_step <= 4096))
    throw InvalidArgument("PlaneSelectorOptions.refine_step must be in (0, 4096] pixels");
  if (!(refine_min_step > 0 && refine_min_step <= refine_step))
    throw InvalidArgument("PlaneSelectorOptions.refine_min_step must be in (0, refine_step]");
  const CensusPattern p = NamedCensus(pattern);
  if (p.pairs.size() > 32)
    throw InvalidArgument("PlaneSelectorOptions.pattern must have at most 32 comparisons ('" + pattern + "' has " +
                          std::to_string(p.pairs.size()) + ")");
}

namespace {

struct Sample {
  std::int32_t x, y;
  std::uint32_t census;  // the left view's census at (x, y)
};

template <class T>
using PageVector = std::vector<T, PageAllocator<T>>;

}  // namespace

namespace {

// The members' spans come from their Segments or from a SpanTable (table
// set: groups must be set).
void SelectPlanesImpl(const ImageView& left, const ImageView& right, const std::vector<Segment>* segments,
                      const SpanTable* table, const SegmentGroups* groups, const SegmentGraph& graph,
                      const std::vector<bool>& reliable, const PlaneSelectorOptions& o, std::vector<Plane>* planes,
                      PlaneSelectorStats* stats, int threads, CensusImage32* right_census,
                      const std::vector<Plane>* own_fits) {
  o.Check();
  CheckInputImage(left, "left");
  CheckInputImage(right, "right");
  CheckSameShape(left, right, "left", "right");
  if (table) table->Check();
  const std::vector<Segment>& units = groups ? groups->groups : *segments;
  const std::size_t n = units.size();
  if (groups && groups->group_of.size() != (table ? table->size() : segments->size()))
    throw InvalidArgument("SelectPlanes: the groups do not belong to these segments");
  if (planes->size() != n || reliable.size() != n || static_cast<std::size_t>(graph.vertex_count()) != n)
    throw InvalidArgument("SelectPlanes: planes, reliable and graph must have one entry per segment");
  // A valid plane is finite (as the fits make them): the fixed-point
  // disparities of a NaN or infinite plane would be arbitrary integers.
  for (std::size_t i = 0; i < n; ++i) {
    const Plane& q = (*planes)[i];
    if (q.valid && !(std::isfinite(q.a) && std::isfinite(q.b) && std::isfinite(q.c)))
      throw InvalidArgument("SelectPlanes: plane " + std::to_string(i) +
                            " is marked valid but has a non-finite coefficient");
  }
  if (own_fits && own_fits->size() != n)
    throw InvalidArgument("SelectPlanes: own_fits has " + std::to_string(own_fits->size()) + " entries for " +
                          std::to_string(n) + " units");
  for (std::size_t i = 0; own_fits && i < n; ++i) {
    const Plane& q = (*own_fits)[i];
    if (q.valid && !(std::isfinite(q.a) && std::isfinite(q.b) && std::isfinite(q.c)))
      throw InvalidArgument("SelectPlanes: own fit " + std::to_string(i) +
                            " is marked valid but has a non-finite coefficient");
  }
  const std::vector<Plane>* const fits = o.own_fits ? own_fits : nullptr;
  PlaneSelectorStats st;
  if (o.passes == 0 || n == 0) {
    if (stats) *stats = st;
    return;
  }
  const CensusPattern pattern = NamedCensus(o.pattern);
  const int bits = static_cast<int>(pattern.pairs.size());
  const int w = left.width;
  if (right_census) {
    const ImageView& cv = right_census->view();
    if (cv.data != right.data || cv.width != right.width || cv.height != right.height || cv.stride != right.stride ||
        cv.channels != right.channels || cv.type != right.type)
      throw InvalidArgument("SelectPlanes: right_census is not the census of the right view");
    if (!(right_census->pattern().pairs == pattern.pairs))
      throw InvalidArgument("SelectPlanes: right_census uses pattern '" + right_census->pattern().name +
                            "', the options '" + o.pattern + "'");
  }

  // One team for every parallel step below (results never depend on it),
  // at most one thread per unit: no step has more items than units that
  // need a thread each (the census bands follow the team's size).
  if (threads > kMaxThreads)
    throw InvalidArgument("SelectPlanes: threads must be at most " + std::to_string(kMaxThreads) + ", got " +
                          std::to_string(threads));
  const int workers = static_cast<int>(std::clamp<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), 1, n));
  std::unique_ptr<detail::Team> team;
  if (workers >= 2) team = std::make_unique<detail::Team>(workers);
  auto run = [&](std::size_t count, const auto& fn) {
    if (team) team->Run(count, fn);
    else for (std::size_t k = 0; k < count; ++k) fn(k, 0);
  };

  // Samples per unit, evenly through its pixels (its members' spans in order):
  // sample k sits at pixel index floor((2k + 1) * area / (2m)).
  // A larger unit gets more samples (a wrong plane on it costs more pixels,
  // and a cost estimated from few samples of a big region is noisy): one per
  // `sample_area` pixels, between `samples` and `max_samples`.
  std::vector<std::size_t> first(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t area = units[i].area;
    const std::int64_t want = o.sample_area > 0 ? area / o.sample_area : 0;
    const std::int64_t m =
        std::min<std::int64_t>(std::clamp<std::int64_t>(want, o.samples, std::max(o.samples, o.max_samples)), area);
    first[i + 1] = first[i] + static_cast<std::size_t>(std::max<std::int64_t>(m, 0));
  }
  // (Mapped blocks, page_allocator.hpp: freed, they leave the process before
  // painting allocates the disparity instead of staying in malloc's heap.)
  PageVector<Sample> samples(first[n]);
  std::vector<std::size_t> made(n, 0);  // samples actually placed (fewer if the spans miss pixels)
  constexpr std::size_t kUnitsPerTask = 64;
  run((n + kUnitsPerTask - 1) / kUnitsPerTask, [&](std::size_t task, int) {
    for (std::size_t i = task * kUnitsPerTask; i < std::min(n, (task + 1) * kUnitsPerTask); ++i) {
      const std::int64_t area = units[i].area;
      const std::int64_t m = static_cast<std::int64_t>(first[i + 1] - first[i]);
      Sample* out = samples.data() + first[i];
      std::int64_t k = 0, seen = 0;
      std::int64_t next = m > 0 ? area / (2 * m) : 0;
      auto take_spans = [&](const Span* b, const Span* e) {
        for (const Span* sp = b; sp != e; ++sp) {
          // Samples index both views: a span outside them is an error, not a stray read.
          if (sp->y < 0 || sp->y >= left.height || sp->x0 < 0 || sp->x1 > w || sp->x0 >= sp->x1)
            throw InvalidArgument("SelectPlanes: unit " + std::to_string(i) + " has a span (y=" + std::to_string(sp->y) +
                                  ", x0=" + std::to_string(sp->x0) + ", x1=" + std::to_string(sp->x1) +
                                  ") outside the " + std::to_string(w) + "x" + std::to_string(left.height) + " image");
          const std::int64_t len = sp->x1 - sp->x0;
          while (k < m && next < seen + len) {
            out[k] = {static_cast<std::int32_t>(sp->x0 + (next - seen)), sp->y, 0u};
            ++k;
            next = ((2 * k + 1) * area) / (2 * m);
          }
          seen += len;
        }
      };
      auto take = [&](const Segment& sg) {
        if (sg.area > 0 && sg.spans.empty())
          throw InvalidArgument("SelectPlanes: segment " + std::to_string(sg.id) + " has no spans");
        take_spans(sg.spans.data(), sg.spans.data() + sg.spans.size());
      };
      if (groups) {
        for (std::int32_t j = groups->member_begin[i]; j < groups->member_begin[i + 1]; ++j) {
          const std::size_t mi = static_cast<std::size_t>(groups->members[static_cast<std::size_t>(j)]);
          if (table) take_spans(table->begin(mi), table->end(mi));
          else take((*segments)[mi]);
        }
        if (table && area > 0 && seen == 0)
          throw InvalidArgument("SelectPlanes: group " + std::to_string(i) + " has no spans in the span table");
      } else {
        take(units[i]);
      }
      // Member after member, each in row order. Not sorted by row: the cost
      // sums are integers (the order cannot change them), and sorting cost
      // more than the locality it bought (selection 153 -> 143 ms at 6 MP).
      made[i] = static_cast<std::size_t>(k);
    }
  });
  {  // Close the gaps left by units whose spans gave fewer samples than planned.
    std::size_t at = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t from = first[i];
      first[i] = at;
      if (at != from) std::copy(samples.begin() + static_cast<std::ptrdiff_t>(from),
                                samples.begin() + static_cast<std::ptrdiff_t>(from + made[i]),
                                samples.begin() + static_cast<std::ptrdiff_t>(at));
      at += made[i];
    }
    first[n] = at;
    samples.resize(at);
  }

  // The right view's census everywhere (candidates read it at any x - d;
  // the caller's, if it computed bands ahead); the left view's only at the
  // samples. Both in bands of rows, as tasks: the samples' first, so that
  // their row order is freed before the right census is complete (the
  // selection's peak memory).
  std::unique_ptr<CensusImage32> own_census;
  if (!right_census) {
    own_census = std::make_unique<CensusImage32>(right, pattern, 8 * workers);
    right_census = own_census.get();
  }
  std::vector<std::size_t> row_begin(static_cast<std::size_t>(left.height) + 1, 0);
  PageVector<std::size_t> order(samples.size());
  {  // Samples by row (counting sort).
    for (const Sample& sm : samples) ++row_begin[static_cast<std::size_t>(sm.y) + 1];
    for (std::size_t y = 0; y < static_cast<std::size_t>(left.height); ++y) row_begin[y + 1] += row_begin[y];
    std::vector<std::size_t> fill(row_begin.begin(), row_begin.end() - 1);
    for (std::size_t k = 0; k < samples.size(); ++k) order[fill[static_cast<std::size_t>(samples[k].y)]++] = k;
  }
  const CensusSampler sampler(pattern);
  const int bands = std::min(left.height, 8 * workers);
  auto band = [&](int b) { return static_cast<int>(static_cast<std::int64_t>(left.height) * b / bands); };
  run(static_cast<std::size_t>(bands), [&](std::size_t task, int) {
    const int b = static_cast<int>(task), y0 = band(b), y1 = band(b + 1);
    if (y0 >= y1) return;
    // With a vectorised single-pixel census (dense windows) every sample is
    // taken on its own (a tenth of the pixels); otherwise a row's census in
    // one vectorised pass costs less than a few dozen single pixels, and
    // only rows with fewer samples take them one by one.
    GreyRowRing grey(left, pattern.radius_y());
    std::vector<const std::uint16_t*> rows;
    std::vector<std::uint16_t> scratch;
    std::vector<std::uint32_t> row_census(static_cast<std::size_t>(w));
    for (int y = y0; y < y1; ++y) {
      const std::size_t rb = row_begin[static_cast<std::size_t>(y)], re = row_begin[static_cast<std::size_t>(y) + 1];
      if (rb == re) continue;
      grey.Window(y, &rows);
      if (!sampler.vectorised() && (re - rb) * 32 >= static_cast<std::size_t>(w)) {
        CensusRow32(rows.data(), w, pattern, row_census.data(), &scratch);
        for (std::size_t k = rb; k < re; ++k) {
          Sample& sm = samples[order[k]];
          sm.census = row_census[static_cast<std::size_t>(sm.x)];
        }
        continue;
      }
      for (std::size_t k = rb; k < re; ++k) {
        Sample& sm = samples[order[k]];
        sm.census = static_cast<std::uint32_t>(sampler.Pixel(rows.data(), left.width, sm.x));
      }
    }
  });
  PageVector<std::size_t>().swap(order);
  // Then the bands of the right census no thread has computed ahead.
  const int census_tasks = right_census->bands() - right_census->bands_done();
  run(static_cast<std::size_t>(std::max(census_tasks, 0)), [&](std::size_t, int) { right_census->ComputeNext(); });
  right_census->Finish();  // bands other threads still compute, if any
  const std::uint32_t* const census_words = right_census->data();
  const double outside = o.outside_cost * bits;
  // Costs are computed on disparities in fixed point (1/256 px): the floor
  // and the interpolation weight are then a shift and a mask, the sums are
  // integers (no floating-point dependency chain), and a local-search move
  // is an integer offset per sample, so undoing a move restores the exact
  // previous disparities (and cost), which lets the search skip moves whose
  // outcome is already known. 1/256 px is far below the precision any
  // plane reaches.
  constexpr int kFracBits = 8;
  constexpr std::int64_t kOne = std::int64_t{1} << kFracBits;
  // 2^22 px: beyond any view's width, and a disparity plus a move's offset
  // (at most refine_step = 4096 px) fits 32 bits in fixed point.
  constexpr double kFixedLimit = 4194304.0;
  auto to_fixed = [&](double d) {
    // Nearest, halves up (floor is inlined; llrint is a library call here).
    return static_cast<std::int64_t>(std::floor(std::clamp(d, -kFixedLimit, kFixedLimit) * static_cast<double>(kOne) + 0.5));
  };
  const std::int64_t dmin = to_fixed(o.min_disparity), dmax = to_fixed(o.max_disparity);
  // Cost of unit i: mean census Hamming distance over its samples (robust to
  // lighting), interpolated linearly between the two integer disparities
  // around each sample's (which favours integers: fine to choose between
  // planes, not to place them to a fraction of a pixel). `sum` is in
  // 1/256 distance units; samples whose correspondence leaves the right view
  // cost `outside` each.
  auto finish = [&](std::int64_t sum, std::int64_t out, std::size_t m) {
    return (static_cast<double>(sum) / static_cast<double>(kOne) + static_cast<double>(out) * outside) /
           static_cast<double>(std::max<std::size_t>(1, m));
  };
  // One sample's term at fixed-point disparity D, read from the census image
  // (-1: the correspondence leaves the right view).
  auto term = [&](const Sample& s, std::int64_t D) -> std::int64_t {
    const std::int64_t dc = std::clamp(D, dmin, dmax);
    const std::int64_t fl = dc >> kFracBits;  // arithmetic shift: floor, also below 0
    const std::int64_t f = dc & (kOne - 1);
    const std::int64_t x0 = s.x - fl;  // right pixel at disparity floor(d)
    const std::int64_t x1 = x0 - 1;    // ... at floor(d) + 1
    if (x1 < 0 || x0 >= w) return -1;
    const std::uint32_t* row = census_words + static_cast<std::size_t>(s.y) * static_cast<std::size_t>(w);
    return (kOne - f) * __builtin_popcount(s.census ^ row[x0]) + f * __builtin_popcount(s.census ^ row[x1]);
  };
  // Two passes. The first computes each sample's fixed-point disparity, and
  // from it the index of the right census word at floor(d) (-1: the
  // correspondence leaves the right view, as in term) and the fraction,
  // and prefetches that word; the second sums the terms from them. The
  // census reads are at random (the image is 23 MB at 6 MP); issued together
  // they overlap instead of stalling one after another. The terms are
  // term's, in the same order.
#if defined(__SSE4_1__)
  // to_fixed(plane(x, y)) for two samples, with the scalar code's double
  // operations in the same order (a*x + b*y, then + c; std::clamp as max
  // then min, which also keeps a NaN; * 256 + 0.5; floor): the same
  // integers, in the two low lanes. *xy: [x0, x1, y0, y1].
  struct PlaneX2 {
    __m128d a, b, c;
  };
  auto plane_x2 = [](const Plane& p) { return PlaneX2{_mm_set1_pd(p.a), _mm_set1_pd(p.b), _mm_set1_pd(p.c)}; };
  // [x0, x1, y0, y1] of two consecutive samples.
  auto xy_x2 = [](const Sample* s2) {
    return _mm_unpacklo_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(&s2[0].x)),
                              _mm_loadl_epi64(reinterpret_cast<const __m128i*>(&s2[1].x)));
  };
  // to_fixed of two doubles.
  auto to_fixed_x2 = [&](__m128d d) {
    const __m128d t = _mm_min_pd(_mm_set1_pd(kFixedLimit), _mm_max_pd(_mm_set1_pd(-kFixedLimit), d));
    return _mm_cvttpd_epi32(
        _mm_floor_pd(_mm_add_pd(_mm_mul_pd(t, _mm_set1_pd(static_cast<double>(kOne))), _mm_set1_pd(0.5))));
  };
  auto fixed_x2 = [&](const PlaneX2& q, const Sample* s2, __m128i* xy) {
    *xy = xy_x2(s2);
    const __m128d x = _mm_cvtepi32_pd(*xy), y = _mm_cvtepi32_pd(_mm_srli_si128(*xy, 8));
    return to_fixed_x2(_mm_add_pd(_mm_add_pd(_mm_mul_pd(q.a, x), _mm_mul_pd(q.b, y)), q.c));
  };
#endif
  struct CostBuf {
    std::vector<std::int64_t> at;    // census word index at floor(d), -1: outside
    std::vector<std::int32_t> frac;  // d - floor(d) in 1/256
  };
  auto cost = [&](std::size_t i, const Plane& p, std::int64_t* evaluations, CostBuf* buf) {
    const std::size_t b = first[i], m = first[i + 1] - b;
    buf->at.resize(m);
    buf->frac.resize(m);
    std::int64_t* const at = buf->at.data();
    std::int32_t* const fr = buf->frac.data();
    auto place = [&](std::size_t k, std::int64_t x0, std::int32_t y) {
      // term's test: x0 - 1 >= 0 and x0 < w.
      if (x0 >= 1 && x0 < w) {
        at[k] = static_cast<std::int64_t>(y) * w + x0;
#if defined(__GNUC__) || defined(__clang__)
        __builtin_prefetch(census_words + at[k] - 1);
#endif
      } else {
        at[k] = -1;
      }
    };
    std::size_t k = 0;
#if defined(__SSE4_1__)
    {  // two samples at a time
      const PlaneX2 q = plane_x2(p);
      const __m128i vdmin = _mm_set1_epi32(static_cast<std::int32_t>(dmin));
      const __m128i vdmax = _mm_set1_epi32(static_cast<std::int32_t>(dmax));
      const __m128i vfrac = _mm_set1_epi32(static_cast<std::int32_t>(kOne - 1));
      for (; k + 2 <= m; k += 2) {
        const Sample* s2 = samples.data() + b + k;
        __m128i xy;
        const __m128i D = fixed_x2(q, s2, &xy);
        const __m128i dc = _mm_min_epi32(_mm_max_epi32(D, vdmin), vdmax);
        _mm_storel_epi64(reinterpret_cast<__m128i*>(fr + k), _mm_and_si128(dc, vfrac));
        const __m128i x0 = _mm_sub_epi32(xy, _mm_srai_epi32(dc, kFracBits));
        place(k, _mm_cvtsi128_si32(x0), s2[0].y);
        place(k + 1, _mm_extract_epi32(x0, 1), s2[1].y);
      }
    }
#endif
    for (; k < m; ++k) {
      const Sample& s = samples[b + k];
      const std::int64_t dc = std::clamp(to_fixed(p(s.x, s.y)), dmin, dmax);
      fr[k] = static_cast<std::int32_t>(dc & (kOne - 1));
      place(k, s.x - (dc >> kFracBits), s.y);  // arithmetic shift: floor, also below 0
    }
    std::int64_t sum = 0, out = 0;
    for (k = 0; k < m; ++k) {
      if (at[k] < 0) {
        ++out;
        continue;
      }
      const std::uint32_t* wd = census_words + at[k];  // wd[0]: floor(d), wd[-1]: floor(d) + 1
      const std::uint32_t c = samples[b + k].census;
      const std::int64_t f = fr[k];
      sum += (kOne - f) * __builtin_popcount(c ^ wd[0]) + f * __builtin_popcount(c ^ wd[-1]);
    }
    ++*evaluations;
    return finish(sum, out, m);
  };

  // The local search perturbs one plane many times. Its state per sample is
  // the fixed-point disparity under the current plane; a move adds an
  // integer offset per sample (constant for the offset moves, proportional
  // to x - cx or y - cy for the slope moves). The fast path reads the
  // Hamming distances at the integer disparities around the starting plane
  // from the images once (kLocal on each side) and costs the moves from
  // them; the reference path (wavefronts = false) reads the images every
  // time. Both compute the same integers.
  constexpr int kLocal = 4;
  constexpr int kSpan = 2 * kLocal + 2;
  // One per worker, each on its own cache lines: `evaluations` is bumped on
  // every cost evaluation, and two workers' scratch in one line would make
  // the threads fight over it (false sharing).
  struct alignas(64) Scratch {
    std::vector<std::int32_t> d;     // current fixed-point disparity per sample (unclamped)
    std::vector<std::int32_t> base;  // integer disparity at the window's centre per sample
    std::vector<std::int8_t> h;      // kSpan Hamming distances per sample; -1: outside the right view
    std::vector<std::int32_t> tx, ty;  // the slope moves' offsets per sample at the current step
    CostBuf cd;                        // cost's census indices and fractions
    std::int64_t evaluations = 0;
  };
  const bool cached = o.wavefronts;
  const std::int32_t dmin32 = static_cast<std::int32_t>(dmin), dmax32 = static_cast<std::int32_t>(dmax);
  auto load_local = [&](std::size_t i, const Plane& p, Scratch* sc) {
    const std::size_t m = first[i + 1] - first[i];
    sc->d.resize(m);
    sc->base.resize(m);
    sc->tx.resize(m);
    sc->ty.resize(m);
    if (cached) sc->h.resize(m * kSpan);
    // Two passes, as in cost: the window's census words prefetched first.
    const Sample* const smp = samples.data() + first[i];
    // The window's words x - b + kLocal down to x - b - kLocal - 1 (its two ends; inside the row).
    auto fetch = [&](const Sample& s, std::int32_t b) {
#if defined(__GNUC__) || defined(__clang__)
      const std::int64_t hi = std::min<std::int64_t>(w - 1, static_cast<std::int64_t>(s.x) - b + kLocal);
      const std::int64_t lo = std::max<std::int64_t>(0, static_cast<std::int64_t>(s.x) - b - kLocal - 1);
      if (lo <= hi) {
        const std::uint32_t* row = census_words + static_cast<std::size_t>(s.y) * static_cast<std::size_t>(w);
        __builtin_prefetch(row + lo);
        __builtin_prefetch(row + hi);
      }
#else
      (void)s;
      (void)b;
#endif
    };
    std::size_t k = 0;
#if defined(__SSE4_1__)
    if (cached) {  // two samples at a time (the plain path keeps the scalar loop)
      const PlaneX2 q = plane_x2(p);
      const __m128i vdmin = _mm_set1_epi32(dmin32), vdmax = _mm_set1_epi32(dmax32);
      for (; k + 2 <= m; k += 2) {
        __m128i xy;
        const __m128i D = fixed_x2(q, smp + k, &xy);
        _mm_storel_epi64(reinterpret_cast<__m128i*>(sc->d.data() + k), D);
        const __m128i b2 = _mm_srai_epi32(_mm_min_epi32(_mm_max_epi32(D, vdmin), vdmax), kFracBits);
        _mm_storel_epi64(reinterpret_cast<__m128i*>(sc->base.data() + k), b2);
        fetch(smp[k], _mm_cvtsi128_si32(b2));
        fetch(smp[k + 1], _mm_extract_epi32(b2, 1));
      }
    }
#endif
    for (; k < m; ++k) {
      const Sample& s = smp[k];
      sc->d[k] = static_cast<std::int32_t>(to_fixed(p(s.x, s.y)));
      if (!cached) continue;
      const std::int32_t b = std::clamp(sc->d[k], dmin32, dmax32) >> kFracBits;
      sc->base[k] = b;
      fetch(s, b);
    }
    if (!cached) return;
    for (k = 0; k < m; ++k) {
      const Sample& s = smp[k];
      const std::int32_t b = sc->base[k];
      const std::uint32_t* row = census_words + static_cast<std::size_t>(s.y) * static_cast<std::size_t>(w);
      std::int8_t* const h = sc->h.data() + k * kSpan;
      // Word j of the window is x - b + kLocal - j.
      const std::int64_t top = static_cast<std::int64_t>(s.x) - b + kLocal;
      if (top - (kSpan - 1) >= 0 && top < w) {  // the whole window inside the row: no tests
        const std::uint32_t* r = row + top;
        for (int j = 0; j < kSpan; ++j) h[j] = static_cast<std::int8_t>(__builtin_popcount(s.census ^ r[-j]));
        continue;
      }
      for (int j = 0; j < kSpan; ++j) {
        const std::int64_t xr = top - j;
        h[j] = static_cast<std::int8_t>(xr < 0 || xr >= w ? -1 : __builtin_popcount(s.census ^ row[xr]));
      }
    }
  };
  // Cost with every sample's disparity moved by sign * (t ? t[k] : tc).
  auto local_cost = [&](std::size_t i, const std::int32_t* t, std::int32_t tc, std::int32_t sign, Scratch* sc) {
    const std::size_t m = first[i + 1] - first[i];
    const Sample* smp = samples.data() + first[i];
    const std::int32_t* d = sc->d.data();
    const std::int32_t* base = sc->base.data();
    const std::int8_t* hh = sc->h.data();
    std::int64_t sum = 0, out = 0;
    auto read = [&](std::size_t k, std::int32_t D) {  // from the images
      const std::int64_t v = term(smp[k], D);
      if (v < 0) ++out;
      else sum += v;
    };
    // One sample from the cached window (or the images beyond it).
    auto one = [&](std::size_t k, std::int32_t D) {
      const std::int32_t dc = std::clamp(D, dmin32, dmax32);
      const std::int32_t j = (dc >> kFracBits) - base[k] + kLocal;
      if (static_cast<std::uint32_t>(j) >= static_cast<std::uint32_t>(kSpan - 1)) {
        read(k, D);
        return;
      }
      const std::int8_t* h = hh + k * kSpan + static_cast<std::size_t>(j);
      const std::int32_t h0 = h[0], h1 = h[1];
      if ((h0 | h1) < 0) {
        ++out;
        return;
      }
      // (1 - f) h0 + f h1 in 1/256 units.
      sum += (h0 << kFracBits) + (dc & static_cast<std::int32_t>(kOne - 1)) * (h1 - h0);
    };
    std::size_t k = 0;
    if (!cached) {
      for (; k < m; ++k) read(k, d[k] + sign * (t ? t[k] : tc));
    } else {
#if defined(__SSE4_1__)
      // Four samples at a time: the same integer terms (the sum cannot
      // depend on their order); a group with a sample beyond the window
      // goes one by one.
      const __m128i vmin = _mm_set1_epi32(dmin32), vmax = _mm_set1_epi32(dmax32);
      const __m128i vlocal = _mm_set1_epi32(kLocal), vjmax = _mm_set1_epi32(kSpan - 2);
      const __m128i vfrac = _mm_set1_epi32(static_cast<std::int32_t>(kOne - 1)), zero = _mm_setzero_si128();
      const __m128i vneg = _mm_set1_epi32(sign < 0 ? -1 : 0), vtc = _mm_set1_epi32(tc);
      const __m128i vstep = _mm_setr_epi32(0, kSpan, 2 * kSpan, 3 * kSpan);
      __m128i acc = zero;
      std::int64_t outs = 0;
      // Each lane sums a quarter of the terms (each at most 32 << 8) in 32
      // bits: exact for up to 2^16 samples; a larger unit (a large
      // max_samples) goes one by one below.
      const std::size_t lane_end = m <= (std::size_t{1} << 16) ? m : 0;
      for (; k + 4 <= lane_end; k += 4) {
        const __m128i tv = t ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(t + k)) : vtc;
        // sign * t with sign = +-1: negate by (t ^ -1) - (-1).
        const __m128i off = _mm_sub_epi32(_mm_xor_si128(tv, vneg), vneg);
        const __m128i D = _mm_add_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(d + k)), off);
        const __m128i dc = _mm_min_epi32(_mm_max_epi32(D, vmin), vmax);
        const __m128i j = _mm_sub_epi32(_mm_add_epi32(_mm_srai_epi32(dc, kFracBits), vlocal),
                                        _mm_loadu_si128(reinterpret_cast<const __m128i*>(base + k)));
        // In the window: 0 <= j < kSpan - 1.
        const __m128i bad = _mm_or_si128(_mm_cmplt_epi32(j, zero), _mm_cmpgt_epi32(j, vjmax));
        if (_mm_movemask_epi8(bad) != 0) {
          for (std::size_t q = k; q < k + 4; ++q) one(q, d[q] + sign * (t ? t[q] : tc));
          continue;
        }
        const __m128i idx = _mm_add_epi32(j, _mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(k * kSpan)), vstep));
        alignas(16) std::int32_t ix[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(ix), idx);
        auto pair = [&](int lane) {  // h[j], h[j + 1] of one sample as one 16-bit load
          std::uint16_t v;
          std::memcpy(&v, hh + ix[lane], sizeof v);
          return static_cast<int>(v);
        };
        const __m128i pr = _mm_setr_epi32(pair(0), pair(1), pair(2), pair(3));
        const __m128i h0 = _mm_srai_epi32(_mm_slli_epi32(pr, 24), 24);  // the first byte, signed
        const __m128i h1 = _mm_srai_epi32(_mm_slli_epi32(pr, 16), 24);  // the second
        const __m128i gone = _mm_cmplt_epi32(_mm_or_si128(h0, h1), zero);  // outside the right view
        outs += __builtin_popcount(static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(gone))));
        const __m128i term4 =
            _mm_add_epi32(_mm_slli_epi32(h0, kFracBits), _mm_mullo_epi32(_mm_and_si128(dc, vfrac), _mm_sub_epi32(h1, h0)));
        acc = _mm_add_epi32(acc, _mm_andnot_si128(gone, term4));
      }
      alignas(16) std::int32_t lanes[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(lanes), acc);
      sum += static_cast<std::int64_t>(lanes[0]) + lanes[1] + lanes[2] + lanes[3];
      out += outs;
#endif
      for (; k < m; ++k) one(k, d[k] + sign * (t ? t[k] : tc));
    }
    ++sc->evaluations;
    return finish(sum, out, m);
  };

  std::vector<Plane>& pl = *planes;
  std::vector<double> own(n, 0);
  run((n + kUnitsPerTask - 1) / kUnitsPerTask, [&](std::size_t task, int) {
    std::int64_t e = 0;  // counted below
    CostBuf buf;
    for (std::size_t i = task * kUnitsPerTask; i < std::min(n, (task + 1) * kUnitsPerTask); ++i)
      own[i] = pl[i].valid ? cost(i, pl[i], &e, &buf) : 1e30;
  });
  for (std::size_t i = 0; i < n; ++i) st.evaluations += pl[i].valid ? 1 : 0;
  std::vector<char> changed(n, 0);

  // A unit's scan can only change its plane if its own plane or a
  // neighbour's changed since its last scan (costs are deterministic), so
  // later passes evaluate only those candidates: identical results, less work.
  std::vector<std::int64_t> changed_at(n, -1), scanned_at(n, -2);
  auto scan = [&](std::size_t i, std::int64_t clock, Scratch* sc) {
    const bool full = changed_at[i] > scanned_at[i];
    const std::int64_t since = scanned_at[i];
    scanned_at[i] = clock;
    // A reliable segment's own plane has the benefit of the doubt.
    double limit = own[i] * (reliable[i] && pl[i].valid ? o.keep_ratio : 1.0);
    int best_nb = -1;
    // The unit's own fit, once (it never changes): its first scan.
    if (fits && since < 0 && !reliable[i] && (*fits)[i].valid &&
        !(pl[i].valid && (*fits)[i].a == pl[i].a && (*fits)[i].b == pl[i].b && (*fits)[i].c == pl[i].c)) {
      const double c = cost(i, (*fits)[i], &sc->evaluations, &sc->cd);
      if (c < limit) {
        limit = c;
        pl[i] = (*fits)[i];
        own[i] = c;
        changed[i] = 1;
        changed_at[i] = clock;
      }
    }
    graph.ForEachNeighbour(static_cast<std::int32_t>(i), [&](std::int32_t nb, double) {
      if (!full && changed_at[static_cast<std::size_t>(nb)] <= since) return;
      const Plane& q = pl[static_cast<std::size_t>(nb)];
      if (!q.valid) return;
      if (pl[i].valid && q.a == pl[i].a && q.b == pl[i].b && q.c == pl[i].c) return;
      const double c = cost(i, q, &sc->evaluations, &sc->cd);
      if (c < limit) {
        limit = c;
        best_nb = nb;
      }
    });
    if (best_nb >= 0) {
      pl[i] = pl[static_cast<std::size_t>(best_nb)];
      own[i] = limit;
      changed[i] = 1;
      changed_at[i] = clock;
    }
    // Local search around the (new) plane, coarse to fine; from an
    // unchanged plane it would end where it ended last time.
    if (!((full || best_nb >= 0) && o.refine_area >= 0 && units[i].area >= o.refine_area && pl[i].valid)) return;
    const Segment& sg = units[i];
    // Like the neighbour candidates, a unit with a plane of its own moves
    // only for a clearly lower cost; the others for any real improvement.
    const double keep = reliable[i] && !changed[i] ? o.keep_ratio : 1.0 - o.refine_margin;
    const double ex = std::max(1, sg.width()), ey = std::max(1, sg.height());
    const double cx = sg.cx(), cy = sg.cy();
    const std::size_t m = first[i + 1] - first[i];
    load_local(i, pl[i], sc);
    for (double delta = o.refine_step; delta >= o.refine_min_step * 0.999; delta *= 0.5) {
      // Moves 0-5: offset +-delta, slope in x by +-delta across the width and
      // in y across the height (pivoting at the centroid).
      const std::int32_t tc = static_cast<std::int32_t>(to_fixed(delta));
      std::size_t n2 = 0;
#if defined(__SSE4_1__)
      {  // two samples at a time, the scalar loop's operations in the same order
        const __m128d gx = _mm_set1_pd(delta / ex), gy = _mm_set1_pd(delta / ey);
        const __m128d vcx = _mm_set1_pd(cx), vcy = _mm_set1_pd(cy);
        for (; n2 + 2 <= m; n2 += 2) {
          const __m128i xy = xy_x2(samples.data() + first[i] + n2);
          const __m128d x = _mm_cvtepi32_pd(xy), y = _mm_cvtepi32_pd(_mm_srli_si128(xy, 8));
          _mm_storel_epi64(reinterpret_cast<__m128i*>(sc->tx.data() + n2), to_fixed_x2(_mm_mul_pd(gx, _mm_sub_pd(x, vcx))));
          _mm_storel_epi64(reinterpret_cast<__m128i*>(sc->ty.data() + n2), to_fixed_x2(_mm_mul_pd(gy, _mm_sub_pd(y, vcy))));
        }
      }
#endif
      for (; n2 < m; ++n2) {
        const Sample& s = samples[first[i] + n2];
        sc->tx[n2] = static_cast<std::int32_t>(to_fixed(delta / ex * (s.x - cx)));
        sc->ty[n2] = static_cast<std::int32_t>(to_fixed(delta / ey * (s.y - cy)));
      }
      // known[k] == version: move k was rejected in the current state, or
      // undoes the last accepted move (back to a state with a higher cost),
      // so it would be rejected again; the fast path skips it. The outcome
      // is the plain search's.
      int known[6] = {-1, -1, -1, -1, -1, -1};
      int version = 0;
      bool improved = true;
      while (improved) {
        improved = false;
        for (int k = 0; k < 6; ++k) {
          if (cached && known[k] == version) continue;
          const std::int32_t sign = k % 2 ? -1 : 1;
          const std::int32_t* t = k < 2 ? nullptr : k < 4 ? sc->tx.data() : sc->ty.data();
          const double c = local_cost(i, t, tc, sign, sc);
          if (!(c < own[i] * keep - 1e-9)) {
            known[k] = version;
            continue;
          }
          Plane& q = pl[i];
          const double sd = static_cast<double>(sign) * delta;
          if (k < 2) {
            q.c += sd;
          } else if (k < 4) {
            const double da = sd / ex;
            q.a += da;
            q.c -= da * cx;
            q.fronto = false;
          } else {
            const double db = sd / ey;
            q.b += db;
            q.c -= db * cy;
            q.fronto = false;
          }
          for (std::size_t j = 0; j < m; ++j) sc->d[j] += sign * (t ? t[j] : tc);
          own[i] = c;
          changed[i] = 1;
          changed_at[i] = clock;
          improved = true;
          known[k ^ 1] = ++version;
        }
      }
    }
  };
  // Sweeps in id order (forward, then backward, ...): good planes travel
  // along the closing order. A unit's scan reads only its neighbours' planes
  // (those before it in the pass as already scanned, the others as left by
  // the previous pass), so only the order of adjacent units matters. Units
  // therefore go in wavefronts: a unit's level is one more than the highest
  // level of its neighbours that come before it in the pass. Units of one
  // level are never adjacent and can be scanned in any order or at once (in
  // parallel); the result is exactly the one-by-one sweep's for any thread
  // count.
  std::vector<Scratch> scratch(static_cast<std::size_t>(workers));
  std::vector<std::int32_t> level(n), by_level(n);
  std::vector<std::size_t> level_begin;
  auto make_levels = [&](bool forward) {
    std::int32_t top = -1;
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t id = static_cast<std::int32_t>(forward ? k : n - 1 - k);
      std::int32_t lv = 0;
      graph.ForEachNeighbour(id, [&](std::int32_t nb, double) {
        if (forward ? nb < id : nb > id) lv = std::max(lv, level[static_cast<std::size_t>(nb)] + 1);
      });
      level[static_cast<std::size_t>(id)] = lv;
      top = std::max(top, lv);
    }
    level_begin.assign(static_cast<std::size_t>(top) + 2, 0);
    for (std::size_t i = 0; i < n; ++i) ++level_begin[static_cast<std::size_t>(level[i]) + 1];
    for (std::size_t l = 0; l + 1 < level_begin.size(); ++l) level_begin[l + 1] += level_begin[l];
    std::vector<std::size_t> fill(level_begin.begin(), level_begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i) by_level[fill[static_cast<std::size_t>(level[i])]++] = static_cast<std::int32_t>(i);
  };
  std::unique_ptr<std::atomic<std::int32_t>[]> pending, ready;  // the threaded sweep's bookkeeping
  if (team) {
    pending.reset(new std::atomic<std::int32_t>[n]);
    ready.reset(new std::atomic<std::int32_t>[n]);
  }
  std::int64_t clock = 0;
  for (int pass = 0; pass < o.passes; ++pass) {
    // The reference order, and one thread's: one unit at a time in id order
    // gives the levels' planes (tested), and consecutive ids are neighbours
    // in the image, so the census reads hit the cache more often than in
    // level order (selection 127 -> 123 ms at 6 MP).
    if (!o.wavefronts || !team) {
      for (std::size_t k = 0; k < n; ++k) scan(pass % 2 == 0 ? k : n - 1 - k, clock++, &scratch[0]);
      continue;
    }
    const bool forward = pass % 2 == 0;
    make_levels(forward);
    const std::int64_t levels = static_cast<std::int64_t>(level_begin.size()) - 1;
    // With threads, a unit is scanned as soon as its neighbours before it in
    // the pass are done (no barrier between levels: most levels hold a few
    // dozen short scans, and in later passes most scans have nothing to
    // do). Its clock is still its level's, so the result is the levels'.
    for (std::size_t i = 0; i < n; ++i) {
      std::int32_t before = 0;
      graph.ForEachNeighbour(static_cast<std::int32_t>(i), [&](std::int32_t nb, double) {
        before += forward ? nb < static_cast<std::int32_t>(i) : nb > static_cast<std::int32_t>(i);
      });
      pending[i].store(before, std::memory_order_relaxed);
      ready[i].store(-1, std::memory_order_relaxed);
    }
    // The ready queue: slot k holds the k-th unit to become ready (each
    // unit becomes ready once); a worker claims the next slot and waits
    // until it is filled. Some unit is always ready or running, since
    // levels grow along every edge, so a claimed slot is always filled.
    std::atomic<std::size_t> tail{0}, head{0};
    std::atomic<bool> failed{false};
    auto push = [&](std::int32_t u) { ready[tail.fetch_add(1, std::memory_order_relaxed)].store(u, std::memory_order_release); };
    for (std::size_t k = level_begin[0]; k < level_begin[1]; ++k) push(by_level[k]);
    const std::int64_t base = clock;
    team->Run(static_cast<std::size_t>(workers), [&](std::size_t, int worker) {
      for (;;) {
        const std::size_t k = head.fetch_add(1, std::memory_order_relaxed);
        if (k >= n) return;
        std::int32_t u;
        while ((u = ready[k].load(std::memory_order_acquire)) < 0) {
          if (failed.load(std::memory_order_relaxed)) return;
          std::this_thread::yield();
        }
        try {
          scan(static_cast<std::size_t>(u), base + level[static_cast<std::size_t>(u)],
               &scratch[static_cast<std::size_t>(worker)]);
        } catch (...) {
          failed.store(true);
          throw;
        }
        graph.ForEachNeighbour(u, [&](std::int32_t nb, double) {
          if ((forward ? nb > u : nb < u) &&
              pending[static_cast<std::size_t>(nb)].fetch_sub(1, std::memory_order_acq_rel) == 1)
            push(nb);
        });
      }
    });
    clock += levels;
  }
  for (const Scratch& sc : scratch) st.evaluations += sc.evaluations;
  for (bool c : changed) st.changed += c;
  if (stats) *stats = st;
}

}  // namespace

void SelectPlanes(const ImageView& left, const ImageView& right, const std::vector<Segment>& segments,
                  const SegmentGroups* groups, const SegmentGraph& graph, const std::vector<bool>& reliable,
                  const PlaneSelectorOptions& options, std::vector<Plane>* planes, PlaneSelectorStats* stats,
                  int threads) {
  SelectPlanesImpl(left, right, &segments, nullptr, groups, graph, reliable, options, planes, stats, threads, nullptr,
                   nullptr);
}

void SelectPlanes(const ImageView& left, const ImageView& right, const SpanTable& spans, const SegmentGroups& groups,
                  const SegmentGraph& graph, const std::vector<bool>& reliable, const PlaneSelectorOptions& options,
                  std::vector<Plane>* planes, PlaneSelectorStats* stats, int threads, CensusImage32* right_census,
                  const std::vector<Plane>* own_fits) {
  SelectPlanesImpl(left, right, nullptr, &spans, &groups, graph, reliable, options, planes, stats, threads,
                   right_census, own_fits);
}

}  // namespace segstereo
