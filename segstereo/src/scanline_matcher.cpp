#include "segstereo/scanline_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "segstereo/errors.hpp"
#include "parallel.hpp"

namespace segstereo {

void ScanlineOptions::Check() const {
  auto fail = [](const std::string& f, const std::string& rule) {
    throw InvalidArgument("ScanlineOptions." + f + " must be " + rule);
  };
  if (candidates < 1 || candidates > kMaxCandidates)
    fail("candidates", "in [1, " + std::to_string(kMaxCandidates) + "], got " + std::to_string(candidates));
  if (!std::isfinite(min_disparity)) fail("min_disparity", "finite");
  if (std::isnan(max_disparity) || max_disparity < min_disparity) fail("max_disparity", ">= min_disparity");
  if (!(slack >= 0)) fail("slack", ">= 0");
  if (!(colour_tolerance > 0)) fail("colour_tolerance", "> 0");
  if (!(gap_cost >= 0)) fail("gap_cost", ">= 0");
  if (!(w_smooth >= 0)) fail("w_smooth", ">= 0");
  if (!(smooth_tolerance > 0)) fail("smooth_tolerance", "> 0");
  if (max_skip < 0 || max_skip > kMaxSkip)
    fail("max_skip", "in [0, " + std::to_string(kMaxSkip) + "], got " + std::to_string(max_skip));
  if (!(w_census >= 0 && w_census <= 1)) fail("w_census", "in [0, 1]");
  if (!(census_saturation > 0 && census_saturation <= 1)) fail("census_saturation", "in (0, 1]");
}

namespace {

// Grey value of pixel x of row y in 8-bit units (the segmenter's grey rule).
template <class T>
double Grey(const T* row, int x, int channels) {
  const T* p = row + static_cast<std::ptrdiff_t>(x) * channels;
  if (channels == 1) return p[0];
  return (static_cast<double>(p[0]) + 2.0 * p[1] + p[2]) / 4.0;
}

// 4 x grey (p0 + 2 p1 + p2; grey input: p0) of every pixel of the rows
// y-2 .. y+2, borders replicated: Grey() times 4 for colour, so comparisons
// of these integers are the comparisons of Grey() (exact in double).
// One band row: a fixed channel count lets the compiler vectorise it.
template <class T, int C>
void GreyBandRow(const T* row, int w, std::int32_t* b) {
  for (int x = 0; x < w; ++x) {
    const T* p = row + static_cast<std::ptrdiff_t>(x) * C;
    if constexpr (C == 1) b[x] = p[0];
    else b[x] = std::int32_t{p[0]} + 2 * std::int32_t{p[1]} + std::int32_t{p[2]};
  }
}

template <class T>
void GreyBand(const ImageView& v, int y, std::vector<std::int32_t>* band) {
  const int w = v.width, pw = w + 4;
  band->resize(5 * static_cast<std::size_t>(pw));
  for (int dy = -2; dy <= 2; ++dy) {
    const T* row = v.row<T>(std::clamp(y + dy, 0, v.height - 1));
    std::int32_t* b = band->data() + static_cast<std::ptrdiff_t>(dy + 2) * pw + 2;  // b[-2 .. w+1]
    if (v.channels == 1) GreyBandRow<T, 1>(row, w, b);
    else if (v.channels == 3) GreyBandRow<T, 3>(row, w, b);
    else GreyBandRow<T, 4>(row, w, b);
    b[-2] = b[-1] = b[0];
    b[w] = b[w + 1] = b[w - 1];
  }
}

// Dense 5x5 census of pixel x of the band's centre row.
std::uint32_t Census5x5(const std::vector<std::int32_t>& band, int width, int x) {
  const std::ptrdiff_t pw = width + 4;
  const std::int32_t* b = band.data() + x + 2;  // column x of row y-2
  const std::int32_t centre = b[2 * pw];
  std::uint32_t bits = 0;
  int k = 0;
  for (int dy = 0; dy < 5; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      if (!dx && dy == 2) continue;
      bits |= static_cast<std::uint32_t>(b[dy * pw + dx] < centre) << k;
      ++k;
    }
  return bits;
}

template <class T>
void MeasureRow(const ImageView& view, const T* row, int width, int channels, double scale,
                std::vector<std::int32_t>* band, SampledRow* sr) {
  const int cc = channels == 1 ? 1 : 3;
  for (RowRun& r : sr->runs) {
    // Integer sums: the same values the double sums had (exact below 2^53).
    std::int64_t sum[3] = {0, 0, 0};
    for (int x = r.x0; x < r.x1; ++x)
      for (int c = 0; c < cc; ++c) sum[c] += row[static_cast<std::ptrdiff_t>(x) * channels + c];
    const double n = (r.x1 - r.x0) * scale;
    for (int c = 0; c < 3; ++c)
      r.colour[static_cast<std::size_t>(c)] = static_cast<float>(static_cast<double>(sum[c < cc ? c : 0]) / n);
  }
  // Sub-pixel boundaries: where the grey profile crosses half-way between the
  // two runs' mean greys, between the last pixel of one and the first of the next.
  auto grey_mean = [&](const RowRun& r) {
    return cc == 1 ? r.colour[0] * scale : (r.colour[0] + 2.0 * r.colour[1] + r.colour[2]) / 4.0 * scale;
  };
  if (sr->runs.size() > 1) GreyBand<T>(view, sr->y, band);
  for (std::size_t k = 0; k < sr->runs.size(); ++k) {
    RowRun& r = sr->runs[k];
    if (k == 0) r.left = static_cast<float>(r.x0) - 0.5f;
    if (k + 1 == sr->runs.size()) {
      r.right = static_cast<float>(width) - 0.5f;
      continue;
    }
    RowRun& nx = sr->runs[k + 1];
    const int x = nx.x0;
    r.edge_census =
        std::uint64_t{Census5x5(*band, width, x - 1)} | (std::uint64_t{Census5x5(*band, width, x)} << 24);
    const double a = Grey(row, x - 1, channels), b = Grey(row, x, channels);
    const double mid = 0.5 * (grey_mean(r) + grey_mean(nx));
    double t = 0.5;
    if (a != b) t = std::clamp((mid - a) / (b - a), 0.0, 1.0);
    r.right = nx.left = static_cast<float>(x - 1 + t);
  }
}

}  // namespace

std::vector<SampledRow> MakeSampledRows(int height, int stride, int first_row) {
  if (stride < 1 || first_row < 0)
    throw InvalidArgument("sampled rows: stride must be >= 1 and first_row >= 0, got " + std::to_string(stride) +
                          " and " + std::to_string(first_row));
  std::vector<SampledRow> rows;
  for (int y = first_row; y < height; y += stride) rows.push_back({y, {}});
  return rows;
}

namespace {

void CheckHasSpans(const Segment& s) {
  if (s.area > 0 && s.spans.empty())
    throw InvalidArgument("sampled rows: segment " + std::to_string(s.id) + " has no spans (segment with keep_spans)");
}

// The segment's spans on row->y (spans are sorted by (y, x0): binary search).
void AppendRowSpans(const Segment& s, bool merge_small, SampledRow* row) {
  const int y = row->y;
  auto it = std::lower_bound(s.spans.begin(), s.spans.end(), y, [](const Span& sp, int yy) { return sp.y < yy; });
  for (; it != s.spans.end() && it->y == y; ++it) {
    RowRun r;
    r.x0 = it->x0;
    r.x1 = it->x1;
    r.left = static_cast<float>(it->x0) - 0.5f;
    r.right = static_cast<float>(it->x1) - 0.5f;
    r.segment = merge_small && s.small ? -1 : s.id;
    row->runs.push_back(r);
  }
}

}  // namespace

void CollectSampledRuns(const Segment& s, int stride, int first_row, bool merge_small, std::vector<SampledRow>* rows) {
  CheckHasSpans(s);
  // Only the sampled rows inside [y0, y1]: spans are sorted by (y, x0), so
  // each sampled row's spans are found by binary search; most segments
  // cross no sampled row at all.
  const int r0 = std::max(first_row, first_row + (s.y0 - first_row + stride - 1) / stride * stride);
  for (int y = r0; y <= s.y1; y += stride) {
    const std::size_t index = static_cast<std::size_t>((y - first_row) / stride);
    if (index >= rows->size())
      throw InvalidArgument("sampled rows: segment " + std::to_string(s.id) + " reaches row " + std::to_string(y) +
                            ", below the image");
    AppendRowSpans(s, merge_small, &(*rows)[index]);
  }
}

std::vector<std::int32_t> SampledRowPositions(int height, int count) {
  if (height < 1) throw InvalidArgument("sampled rows: height must be >= 1, got " + std::to_string(height));
  if (count < 1) throw InvalidArgument("sampled rows: count must be >= 1, got " + std::to_string(count));
  const std::int64_t n = std::min(count, height);
  std::vector<std::int32_t> ys(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k)
    ys[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(((2 * k + 1) * height) / (2 * n));
  return ys;
}

std::vector<SampledRow> MakeSampledRows(const std::vector<std::int32_t>& positions) {
  std::vector<SampledRow> rows;
  rows.reserve(positions.size());
  for (std::size_t k = 0; k < positions.size(); ++k) {
    if (positions[k] < 0 || (k > 0 && positions[k] <= positions[k - 1]))
      throw InvalidArgument("sampled rows: positions must be >= 0, increasing and distinct (row " +
                            std::to_string(k) + " is y = " + std::to_string(positions[k]) + ")");
    rows.push_back({positions[k], {}});
  }
  return rows;
}

void CollectSampledRuns(const Segment& s, bool merge_small, std::vector<SampledRow>* rows) {
  CheckHasSpans(s);
  // The sampled rows inside [y0, y1] (binary search: most segments cross none).
  auto row = std::lower_bound(rows->begin(), rows->end(), s.y0,
                              [](const SampledRow& r, int y) { return r.y < y; });
  for (; row != rows->end() && row->y <= s.y1; ++row) {
    AppendRowSpans(s, merge_small, &*row);
  }
}

void FinishSampledRows(const ImageView& image, double intensity_scale, bool merge_small,
                       std::vector<SampledRow>* rows) {
  CheckInputImage(image, "image");
  if (!(intensity_scale > 0)) throw InvalidArgument("sampled rows: intensity_scale must be > 0");
  std::vector<std::int32_t> band;  // MeasureRow scratch
  // Runs arrive in closing order. A row's runs tile it, so each x0 names one
  // run: placing them by x0 (O(runs)) replaces sorting 40-byte records; a row
  // that does not tile falls back to the sort, whose checks name the fault.
  std::vector<std::int32_t> at(static_cast<std::size_t>(image.width) + 1, -1);
  std::vector<RowRun> placed;
  for (SampledRow& sr : *rows) {
    if (sr.y < 0 || sr.y >= image.height)
      throw InvalidArgument("sampled rows: row " + std::to_string(sr.y) + " is outside the image");
    bool tiles = true;
    for (std::size_t k = 0; k < sr.runs.size() && tiles; ++k) {
      const RowRun& r = sr.runs[k];
      tiles = r.x0 >= 0 && r.x0 < r.x1 && r.x1 <= image.width && at[static_cast<std::size_t>(r.x0)] < 0;
      if (tiles) at[static_cast<std::size_t>(r.x0)] = static_cast<std::int32_t>(k);
    }
    if (tiles) {
      placed.clear();
      for (int x = 0; x < image.width && tiles;) {
        const std::int32_t k = at[static_cast<std::size_t>(x)];
        tiles = k >= 0;
        if (tiles) {
          placed.push_back(sr.runs[static_cast<std::size_t>(k)]);
          x = sr.runs[static_cast<std::size_t>(k)].x1;
        }
      }
      tiles = tiles && placed.size() == sr.runs.size();  // no run left out (an overlap)
    }
    for (const RowRun& r : sr.runs)
      if (r.x0 >= 0 && r.x0 < image.width) at[static_cast<std::size_t>(r.x0)] = -1;
    if (tiles) sr.runs.swap(placed);
    else std::sort(sr.runs.begin(), sr.runs.end(), [](const RowRun& a, const RowRun& b) { return a.x0 < b.x0; });
    int expect = 0;
    for (const RowRun& r : sr.runs) {
      if (r.x0 != expect || r.x1 <= r.x0)
        throw InvalidArgument("sampled rows: the spans of row " + std::to_string(sr.y) +
                              " do not tile the row (gap or overlap at x = " + std::to_string(r.x0) + ")");
      expect = r.x1;
    }
    if (expect != image.width)
      throw InvalidArgument("sampled rows: the spans of row " + std::to_string(sr.y) + " end at x = " +
                            std::to_string(expect) + ", not at the image width");
    if (merge_small) {
      std::size_t w = 0;
      for (std::size_t k = 0; k < sr.runs.size(); ++k) {
        if (w > 0 && sr.runs[k].segment < 0 && sr.runs[w - 1].segment < 0) {
          sr.runs[w - 1].x1 = sr.runs[k].x1;
          sr.runs[w - 1].right = sr.runs[k].right;
        } else {
          sr.runs[w++] = sr.runs[k];
        }
      }
      sr.runs.resize(w);
    }
    if (image.type == PixelType::kU8)
      MeasureRow(image, image.row<std::uint8_t>(sr.y), image.width, image.channels, intensity_scale, &band, &sr);
    else
      MeasureRow(image, image.row<std::uint16_t>(sr.y), image.width, image.channels, intensity_scale, &band, &sr);
  }
}

std::vector<SampledRow> ExtractSampledRows(const std::vector<Segment>& segments, const ImageView& image,
                                           int stride, int first_row, double intensity_scale, bool merge_small) {
  CheckInputImage(image, "image");
  std::vector<SampledRow> rows = MakeSampledRows(image.height, stride, first_row);
  for (const Segment& s : segments) CollectSampledRuns(s, stride, first_row, merge_small, &rows);
  FinishSampledRows(image, intensity_scale, merge_small, &rows);
  return rows;
}

std::vector<SampledRow> ExtractSampledRows(const std::vector<Segment>& segments, const ImageView& image,
                                           const std::vector<std::int32_t>& positions, double intensity_scale,
                                           bool merge_small) {
  CheckInputImage(image, "image");
  for (std::int32_t y : positions)
    if (y >= image.height)
      throw InvalidArgument("sampled rows: row " + std::to_string(y) + " is outside the image of height " +
                            std::to_string(image.height));
  std::vector<SampledRow> rows = MakeSampledRows(positions);
  for (const Segment& s : segments) CollectSampledRuns(s, merge_small, &rows);
  FinishSampledRows(image, intensity_scale, merge_small, &rows);
  return rows;
}

namespace {

struct Moments {
  double n = 0, s[3] = {0, 0, 0}, ss[3] = {0, 0, 0};
  void Add(const std::vector<SampledRow>& rows) {
    for (const SampledRow& r : rows)
      for (const RowRun& run : r.runs) {
        const double w = run.x1 - run.x0;
        n += w;
        for (int c = 0; c < 3; ++c) {
          s[c] += w * run.colour[static_cast<std::size_t>(c)];
          ss[c] += w * run.colour[static_cast<std::size_t>(c)] * run.colour[static_cast<std::size_t>(c)];
        }
      }
  }
  double mean(int c) const { return n > 0 ? s[c] / n : 0.0; }
  double sd(int c) const { return n > 0 ? std::sqrt(std::max(0.0, ss[c] / n - mean(c) * mean(c))) : 0.0; }
};

}  // namespace

void MatchColourStatistics(const std::vector<SampledRow>& left, std::vector<SampledRow>* right) {
  Moments ml, mr;
  ml.Add(left);
  mr.Add(*right);
  if (ml.n <= 0 || mr.n <= 0) return;
  for (int c = 0; c < 3; ++c) {
    // Flat views (sd 0) keep their gain; only the offset moves.
    const double gain = mr.sd(c) > 1e-6 && ml.sd(c) > 1e-6 ? ml.sd(c) / mr.sd(c) : 1.0;
    const double offset = ml.mean(c) - gain * mr.mean(c);
    for (SampledRow& r : *right)
      for (RowRun& run : r.runs)
        run.colour[static_cast<std::size_t>(c)] =
            static_cast<float>(gain * run.colour[static_cast<std::size_t>(c)] + offset);
  }
}

namespace {

struct Edge {
  double pos;
  const float* cl;  // colour left of the edge
  const float* cr;  // colour right of the edge
  std::uint64_t census;
};

void RowEdges(const SampledRow& row, std::vector<Edge>* edges) {
  edges->clear();
  for (std::size_t k = 0; k + 1 < row.runs.size(); ++k)
    edges->push_back({row.runs[k].right, row.runs[k].colour.data(), row.runs[k + 1].colour.data(),
                      row.runs[k].edge_census});
}

double ColourDist(const float* a, const float* b, int channels) {
  double d = 0;
  for (int c = 0; c < channels; ++c) d += std::abs(static_cast<double>(a[c]) - b[c]);
  return d / channels;
}

}  // namespace

namespace {
void MatchRows(const std::vector<SampledRow>& left, const std::vector<SampledRow>& right, const ScanlineOptions& o,
               std::size_t begin, std::size_t end, std::vector<std::vector<EdgeMatch>>* out_rows,
               ScanlineStats* stats);
}  // namespace

std::vector<std::vector<EdgeMatch>> MatchScanlines(const std::vector<SampledRow>& left,
                                                   const std::vector<SampledRow>& right,
                                                   const ScanlineOptions& o, ScanlineStats* stats, int threads) {
  o.Check();
  if (left.size() != right.size())
    throw InvalidArgument("MatchScanlines: " + std::to_string(left.size()) + " left rows but " +
                          std::to_string(right.size()) + " right rows");
  if (threads < 1 || threads > kMaxThreads)
    throw InvalidArgument("MatchScanlines: threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                          std::to_string(threads));
  std::vector<std::vector<EdgeMatch>> out(left.size());
  std::vector<ScanlineStats> piece_stats(static_cast<std::size_t>(threads));
  detail::ParallelFor(threads, left.size(), [&](std::size_t begin, std::size_t end, std::size_t piece) {
    MatchRows(left, right, o, begin, end, &out, &piece_stats[piece]);
  });
  ScanlineStats st;
  for (const ScanlineStats& p : piece_stats) {
    st.rows += p.rows;
    st.left_edges += p.left_edges;
    st.right_edges += p.right_edges;
    st.matched += p.matched;
    st.cells += p.cells;
  }
  if (stats) *stats = st;
  return out;
}

namespace {

void MatchRows(const std::vector<SampledRow>& left, const std::vector<SampledRow>& right, const ScanlineOptions& o,
               std::size_t begin, std::size_t end, std::vector<std::vector<EdgeMatch>>* out_rows,
               ScanlineStats* stats) {
  const double inf = std::numeric_limits<double>::infinity();
  const int K = o.candidates, G = o.max_skip;
  std::vector<std::vector<EdgeMatch>>& out = *out_rows;
  ScanlineStats st;  // local: threads' stats are written once, at the end (no false sharing)
  std::vector<Edge> le, re;
  std::vector<int> jlo, jhi;
  std::vector<double> F;
  std::vector<std::int32_t> prev;  // predecessor state index, -1 = chain start
  std::vector<double> best_row;    // min over j of F(i, j)
  std::vector<int> best_row_j;
  for (std::size_t r = begin; r < end; ++r) {
    if (left[r].y != right[r].y)
      throw InvalidArgument("MatchScanlines: row " + std::to_string(r) + " is y = " + std::to_string(left[r].y) +
                            " on the left but y = " + std::to_string(right[r].y) + " on the right");
    // Colour channels actually present (grey rows carry the grey in every slot).
    const int channels = 3;
    RowEdges(left[r], &le);
    RowEdges(right[r], &re);
    const int nl = static_cast<int>(le.size()), nr = static_cast<int>(re.size());
    ++st.rows;
    st.left_edges += nl;
    st.right_edges += nr;
    if (nl == 0 || nr == 0) continue;
    // State indices (prev) are int32.
    if (static_cast<std::int64_t>(nl) * K > std::numeric_limits<std::int32_t>::max())
      throw InvalidArgument("MatchScanlines: row " + std::to_string(left[r].y) + " has " + std::to_string(nl) +
                            " left edges; edges x ScanlineOptions.candidates (" + std::to_string(K) +
                            ") must be below 2^31");
    // Candidate window of right edges per left edge: contiguous [jlo, jhi].
    jlo.assign(static_cast<std::size_t>(nl), 0);
    jhi.assign(static_cast<std::size_t>(nl), -1);
    for (int i = 0; i < nl; ++i) {
      const double hi = le[static_cast<std::size_t>(i)].pos - (o.min_disparity - o.slack);
      const double lo = le[static_cast<std::size_t>(i)].pos - (o.max_disparity + o.slack);
      int j1 = static_cast<int>(std::upper_bound(re.begin(), re.end(), hi,
                                                 [](double v, const Edge& e) { return v < e.pos; }) -
                                re.begin()) - 1;
      int j0 = std::max(0, j1 - K + 1);
      while (j0 <= j1 && re[static_cast<std::size_t>(j0)].pos < lo) ++j0;
      jlo[static_cast<std::size_t>(i)] = j0;
      jhi[static_cast<std::size_t>(i)] = j1;
    }
    F.assign(static_cast<std::size_t>(nl) * K, inf);
    prev.assign(static_cast<std::size_t>(nl) * K, -1);
    best_row.assign(static_cast<std::size_t>(nl), inf);
    best_row_j.assign(static_cast<std::size_t>(nl), -1);
    auto idx = [&](int i, int j) { return static_cast<std::size_t>(i) * K + static_cast<std::size_t>(j - jlo[static_cast<std::size_t>(i)]); };
    // Restart term: the best chain ending at least G+2 edges back, plus the
    // gaps since; or nothing matched before (i gaps).
    double restart = inf;
    int restart_state = -1;
    for (int i = 0; i < nl; ++i) {
      const Edge& a = le[static_cast<std::size_t>(i)];
      if (i - G - 2 >= 0) {
        const int k = i - G - 2;
        const double cand = best_row[static_cast<std::size_t>(k)] + o.gap_cost * (G + 1);
        restart += o.gap_cost;
        if (cand < restart && best_row_j[static_cast<std::size_t>(k)] >= 0) {
          restart = cand;
          restart_state = static_cast<int>(idx(k, best_row_j[static_cast<std::size_t>(k)]));
        }
      }
      const double fresh = o.gap_cost * i;
      double start_cost = fresh;
      int start_state = -1;
      if (restart < fresh) {
        start_cost = restart;
        start_state = restart_state;
      }
      for (int j = jlo[static_cast<std::size_t>(i)]; j <= jhi[static_cast<std::size_t>(i)]; ++j) {
        const Edge& b = re[static_cast<std::size_t>(j)];
        const double dl = ColourDist(a.cl, b.cl, channels), dr = ColourDist(a.cr, b.cr, channels);
        const double t = o.colour_tolerance;
        const double colour = 0.5 * std::min(1.0, std::min(dl, dr) / t) + 0.5 * std::min(1.0, std::max(dl, dr) / t);
        const double census =
            std::min(1.0, __builtin_popcountll(a.census ^ b.census) / (48.0 * o.census_saturation));
        const double c = (1.0 - o.w_census) * colour + o.w_census * census;
        const double d = a.pos - b.pos;
        double best = start_cost + o.w_smooth;
        int best_prev = start_state;
        for (int ip = std::max(0, i - 1 - G); ip < i; ++ip) {
          const int j0 = std::max(jlo[static_cast<std::size_t>(ip)], j - 1 - G);
          const int j1 = std::min(jhi[static_cast<std::size_t>(ip)], j - 1);
          for (int jp = j0; jp <= j1; ++jp) {
            const std::size_t s = idx(ip, jp);
            const double fp = F[s];
            if (fp == inf) continue;
            const double dp = le[static_cast<std::size_t>(ip)].pos - re[static_cast<std::size_t>(jp)].pos;
            const double v = fp + o.gap_cost * ((i - ip - 1) + (j - jp - 1)) +
                             o.w_smooth * std::min(std::abs(d - dp), o.smooth_tolerance) / o.smooth_tolerance;
            if (v < best) {
              best = v;
              best_prev = static_cast<int>(s);
            }
          }
        }
        ++st.cells;
        const std::size_t s = idx(i, j);
        F[s] = best + c;
        prev[s] = best_prev;
        if (F[s] < best_row[static_cast<std::size_t>(i)]) {
          best_row[static_cast<std::size_t>(i)] = F[s];
          best_row_j[static_cast<std::size_t>(i)] = j;
        }
      }
    }
    // Best end: a final match followed by gaps, or nothing matched.
    double total = o.gap_cost * nl;
    int end_state = -1;
    for (int i = 0; i < nl; ++i) {
      if (best_row_j[static_cast<std::size_t>(i)] < 0) continue;
      const double v = best_row[static_cast<std::size_t>(i)] + o.gap_cost * (nl - 1 - i);
      if (v < total) {
        total = v;
        end_state = static_cast<int>(idx(i, best_row_j[static_cast<std::size_t>(i)]));
      }
    }
    std::vector<EdgeMatch>& row_out = out[r];
    for (int s = end_state; s >= 0; s = prev[static_cast<std::size_t>(s)]) {
      const int i = s / K;
      const int j = jlo[static_cast<std::size_t>(i)] + s % K;
      EdgeMatch m;
      m.edge = i;
      m.right_edge = j;
      m.disparity = static_cast<float>(le[static_cast<std::size_t>(i)].pos - re[static_cast<std::size_t>(j)].pos);
      const double prev_f = prev[static_cast<std::size_t>(s)] >= 0 ? F[static_cast<std::size_t>(prev[static_cast<std::size_t>(s)])] : 0.0;
      m.cost = static_cast<float>(F[static_cast<std::size_t>(s)] - prev_f);
      row_out.push_back(m);
    }
    std::reverse(row_out.begin(), row_out.end());
    st.matched += static_cast<std::int64_t>(row_out.size());
  }
  *stats = st;
}

}  // namespace

}  // namespace segstereo
