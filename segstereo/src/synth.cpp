// Synthetic scenes: the fast scanline renderer.
//
// Both views are rendered row by row. Along one line y of a view, every
// surface covers a few x-intervals (exact, from its shape) and its disparity
// is affine in x (left: d = a*x + (b*y + c); right: d = (a*xr + b*y + c)/(1-a)),
// so the visible surface along the line is the upper envelope of a few affine
// functions over intervals: a short list of pieces [x0, next x0) -> surface.
// Each pixel then looks its surface up by walking these lists. A pixel whose
// S*S edge samples all see the centre's surface is shaded once at its centre
// (textures are band-limited); others average their samples (anti-aliased
// edges). Rows are independent, so threads take rows in any order and the
// output cannot depend on the thread count.
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "parallel.hpp"
#include "synth_internal.hpp"

namespace segstereo {

using namespace synth_detail;

namespace {

struct Piece {
  double x0;    // the piece covers [x0, next piece's x0)
  int surface;  // index into Layout::surfaces
};

struct LineScratch {
  struct Event {
    double x;
    int surface;
    bool start;  // the surface's interval starts (true) or ends (false) at x
  };
  std::vector<Interval> intervals;
  std::vector<Event> events;
  std::vector<int> cover;    // surfaces covering the current elementary segment
  std::vector<double> p, q;  // per surface: d = p*x + q along the line
};

// The visible-surface pieces of line y of a view (0 left, 1 right) over
// [lo, hi]. The first piece starts at lo.
void BuildLine(const Layout& L, int view, double y, double lo, double hi, LineScratch& sc, std::vector<Piece>& out) {
  out.clear();
  sc.events.clear();
  sc.cover.clear();
  const int n = static_cast<int>(L.surfaces.size());
  sc.p.resize(static_cast<std::size_t>(n));
  sc.q.resize(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    const Surface& surf = L.surfaces[static_cast<std::size_t>(s)];
    const Shape& shape = surf.shape;
    if (!(y >= shape.y_min && y <= shape.y_max)) continue;
    const Plane& pl = surf.plane;
    if (view == 0) {
      sc.p[static_cast<std::size_t>(s)] = pl.a;
      sc.q[static_cast<std::size_t>(s)] = pl.b * y + pl.c;
    } else {
      sc.p[static_cast<std::size_t>(s)] = pl.a / (1.0 - pl.a);
      sc.q[static_cast<std::size_t>(s)] = (pl.b * y + pl.c) / (1.0 - pl.a);
    }
    if (shape.kind == ShapeKind::kEverything) {
      sc.events.push_back({lo, s, true});
      sc.events.push_back({hi, s, false});
      continue;
    }
    sc.intervals.clear();
    if (view == 0) {
      shape.RowIntervals(y, lo, hi, sc.intervals);
    } else {
      // Left-coordinate range that maps into [lo, hi] (monotone: a < 1).
      shape.RowIntervals(y, pl.LeftX(lo, y), pl.LeftX(hi, y), sc.intervals);
    }
    for (const Interval& iv : sc.intervals) {
      double x0 = iv.x0, x1 = iv.x1;
      if (view == 1) {  // x_right = x_left - d
        x0 = std::max(lo, x0 - pl.At(x0, y));
        x1 = std::min(hi, x1 - pl.At(x1, y));
      }
      if (x0 < x1) {
        sc.events.push_back({x0, s, true});
        sc.events.push_back({x1, s, false});
      }
    }
  }
  // Sweep the interval ends left to right, keeping the covering set: with
  // many objects this stays O(E log E + E * overlap) instead of testing every
  // interval for every elementary segment. Ties in x need no order: all
  // events at one x are applied before the segment starting there is solved.
  std::sort(sc.events.begin(), sc.events.end(),
            [](const LineScratch::Event& a, const LineScratch::Event& b) { return a.x < b.x; });

  auto push = [&out](double x, int s) {
    if (out.empty() || out.back().surface != s) out.push_back({x, s});
  };
  for (std::size_t k = 0; k < sc.events.size();) {
    const double e0 = sc.events[k].x;
    for (; k < sc.events.size() && sc.events[k].x == e0; ++k) {
      const LineScratch::Event& e = sc.events[k];
      if (e.start) {
        sc.cover.push_back(e.surface);
      } else {
        // A surface's intervals on one line are disjoint, so it is in the set once.
        const auto it = std::find(sc.cover.begin(), sc.cover.end(), e.surface);
        if (it != sc.cover.end()) sc.cover.erase(it);
      }
    }
    if (k == sc.events.size() || e0 >= hi) break;  // nothing right of the last end
    const double e1 = sc.events[k].x;
    if (sc.cover.empty()) continue;  // cannot happen: the background covers [lo, hi]
    // Winner just right of e0: largest d, then steepest rise, then last index.
    int cur = sc.cover[0];
    double cur_d = sc.p[cur] * e0 + sc.q[cur];
    for (int s : sc.cover) {
      const double d = sc.p[s] * e0 + sc.q[s];
      if (d > cur_d || (d == cur_d && (sc.p[s] > sc.p[cur] || (sc.p[s] == sc.p[cur] && s > cur)))) {
        cur = s;
        cur_d = d;
      }
    }
    push(e0, cur);
    // Surfaces that rise faster than the winner overtake it where they cross
    // (interpenetrating planes); slopes only grow, so this ends.
    double x = e0;
    for (;;) {
      int next = -1;
      double next_x = e1;
      for (int s : sc.cover) {
        if (!(sc.p[s] > sc.p[cur])) continue;
        const double xc = (sc.q[cur] - sc.q[s]) / (sc.p[s] - sc.p[cur]);
        // Ties: steeper first, then the later index, so the result does not
        // depend on the order of the covering set.
        if (xc > x && (xc < next_x || (xc == next_x && next >= 0 &&
                                       (sc.p[s] > sc.p[next] || (sc.p[s] == sc.p[next] && s > next))))) {
          next = s;
          next_x = xc;
        }
      }
      if (next < 0) break;
      x = next_x;
      cur = next;
      push(x, cur);
    }
  }
}

// Index of the piece containing x (pieces sorted, first starts at lo <= x).
inline std::size_t FindPiece(const std::vector<Piece>& line, double x) {
  const auto it = std::upper_bound(line.begin(), line.end(), x, [](double v, const Piece& p) { return v < p.x0; });
  return it == line.begin() ? 0 : static_cast<std::size_t>(it - line.begin()) - 1;
}

// Moves k forward to the piece containing x (x not smaller than at the last call).
inline void Advance(const std::vector<Piece>& line, double x, std::size_t& k) {
  while (k + 1 < line.size() && line[k + 1].x0 <= x) ++k;
}

struct RowScratch {
  LineScratch line;
  std::vector<Piece> centre[2];
  std::vector<std::vector<Piece>> samples[2];
  std::vector<std::size_t> first, last;
};

void RenderRow(const Layout& L, int y, RowScratch& rs, SynthScene& scene) {
  const int W = L.width, S = L.aa_samples, nc = L.channels;
  const double lo = -1.0, hi = static_cast<double>(W);  // covers every footprint [x-0.5, x+0.5]
  const double yc = y;
  for (int view = 0; view < 2; ++view) {
    BuildLine(L, view, yc, lo, hi, rs.line, rs.centre[view]);
    rs.samples[view].resize(static_cast<std::size_t>(S));
    if (S > 1)
      for (int j = 0; j < S; ++j)
        BuildLine(L, view, yc + SampleOffset(j, S), lo, hi, rs.line, rs.samples[view][static_cast<std::size_t>(j)]);
  }
  rs.first.assign(static_cast<std::size_t>(S), 0);
  rs.last.assign(static_cast<std::size_t>(S), 0);
  const double inv_samples = 1.0 / (static_cast<double>(S) * S);

  for (int view = 0; view < 2; ++view) {
    const std::vector<Piece>& C = rs.centre[view];
    const std::vector<Piece>& other = rs.centre[1 - view];
    // With one sample per axis the only sample line is the centre line.
    auto sample_line = [&](int j) -> const std::vector<Piece>& {
      return S > 1 ? rs.samples[view][static_cast<std::size_t>(j)] : C;
    };
    float* gt = (view == 0 ? scene.gt : scene.gt_right).row(y);
    std::int32_t* labels = (view == 0 ? scene.labels : scene.labels_right).row(y);
    std::uint8_t* nonocc = (view == 0 ? scene.nonocc : scene.nonocc_right).row(y);
    std::uint8_t* img = (view == 0 ? scene.left : scene.right).row(y);
    std::fill(rs.first.begin(), rs.first.end(), 0);
    std::fill(rs.last.begin(), rs.last.end(), 0);
    std::size_t ci = 0;
    for (int x = 0; x < W; ++x) {
      const double xc = x;
      Advance(C, xc, ci);
      const int sc = C[ci].surface;
      const Surface& s = L.surfaces[static_cast<std::size_t>(sc)];
      // Ground truth at the pixel centre.
      const double xl = view == 0 ? xc : s.plane.LeftX(xc, yc);
      const double d = s.plane.At(xl, yc);
      gt[x] = static_cast<float>(d);
      labels[x] = sc;
      // Visible in the other view iff it lands inside that frame and the
      // surface seen there is this one.
      const double xo = view == 0 ? xc - d : xc + d;
      nonocc[x] = (xo >= -0.5 && xo < W - 0.5 && other[FindPiece(other, xo)].surface == sc) ? 255 : 128;

      // Is every edge sample on the centre's surface?
      bool pure = true;
      for (int j = 0; j < S && pure; ++j) {
        const std::vector<Piece>& line = sample_line(j);
        std::size_t& f = rs.first[static_cast<std::size_t>(j)];
        std::size_t& l = rs.last[static_cast<std::size_t>(j)];
        Advance(line, xc + SampleOffset(0, S), f);
        Advance(line, xc + SampleOffset(S - 1, S), l);
        if (f == l) {
          pure = line[f].surface == sc;
        } else {
          std::size_t k = f;
          for (int i = 0; i < S && pure; ++i) {
            Advance(line, xc + SampleOffset(i, S), k);
            pure = line[k].surface == sc;
          }
        }
      }
      float rgb[3];
      if (pure) {
        Shade(L, s, xl, yc, rgb);
      } else {
        double acc[3] = {0.0, 0.0, 0.0};
        for (int j = 0; j < S; ++j) {
          const std::vector<Piece>& line = sample_line(j);
          const double ys = yc + SampleOffset(j, S);
          // rs.first[j] may lag when the purity loop stopped early; Advance catches up.
          std::size_t k = rs.first[static_cast<std::size_t>(j)];
          Advance(line, xc + SampleOffset(0, S), k);
          rs.first[static_cast<std::size_t>(j)] = k;
          for (int i = 0; i < S; ++i) {
            const double xs = xc + SampleOffset(i, S);
            Advance(line, xs, k);
            const Surface& w = L.surfaces[static_cast<std::size_t>(line[k].surface)];
            float sample[3];
            Shade(L, w, view == 0 ? xs : w.plane.LeftX(xs, ys), ys, sample);
            for (int c = 0; c < 3; ++c) acc[c] += sample[c];
          }
        }
        for (int c = 0; c < 3; ++c) rgb[c] = static_cast<float>(acc[c] * inv_samples);
      }
      WritePixel(L, view, x, y, rgb, img + static_cast<std::size_t>(x) * static_cast<std::size_t>(nc));
    }
  }
}

}  // namespace

SynthScene RenderSynthScene(const SynthOptions& options) {
  options.Check();
  const Layout L = MakeLayout(options);
  const int W = options.width, H = options.height;
  SynthScene scene;
  scene.left.Reset(W, H, options.channels);
  scene.right.Reset(W, H, options.channels);
  scene.gt.Reset(W, H);
  scene.gt_right.Reset(W, H);
  scene.nonocc.Reset(W, H);
  scene.nonocc_right.Reset(W, H);
  scene.labels.Reset(W, H);
  scene.labels_right.Reset(W, H);

  // Rows are handed out in small blocks from a counter: balances uneven rows;
  // every row is a pure function of (layout, y), so the order does not matter.
  constexpr int kRowsPerTask = 4;
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min({threads, kMaxThreads, (H + kRowsPerTask - 1) / kRowsPerTask}));
  std::atomic<int> next_row{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&]() {
    try {
      RowScratch rs;
      for (;;) {
        const int y0 = next_row.fetch_add(kRowsPerTask);
        if (y0 >= H) break;
        for (int y = y0; y < std::min(H, y0 + kRowsPerTask); ++y) RenderRow(L, y, rs, scene);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next_row.store(H);  // stop the others early
    }
  };
  {
    detail::JoinedThreads pool(static_cast<std::size_t>(threads - 1));
    try {
      for (int t = 1; t < threads; ++t)
        pool.Start(work, static_cast<std::size_t>(t) + 1, static_cast<std::size_t>(threads));
    } catch (...) {
      next_row.store(H);  // the threads started stop early; `pool` joins them
      throw;
    }
    work();
  }
  if (error) std::rethrow_exception(error);

  FinishScene(L, options.ndisp_margin, scene);
  return scene;
}

}  // namespace segstereo
