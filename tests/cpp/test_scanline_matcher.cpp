#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "segstereo/errors.hpp"
#include "segstereo/scanline_matcher.hpp"
#include "segstereo/segmenter.hpp"
#include "segstereo/synth.hpp"

#include "test_support.hpp"

namespace segstereo {
namespace {

using testing::ExpectThrowWith;

// A row of runs with the given widths and grey levels starting at x0 (sub-pixel
// boundaries at the pixel edges), each run its own segment id.
SampledRow MakeRow(int y, double x0, const std::vector<double>& widths, const std::vector<float>& grey) {
  SampledRow r;
  r.y = y;
  double x = x0;
  for (std::size_t k = 0; k < widths.size(); ++k) {
    RowRun run;
    run.left = static_cast<float>(x);
    x += widths[k];
    run.right = static_cast<float>(x);
    run.x0 = static_cast<int>(std::ceil(run.left));
    run.x1 = static_cast<int>(std::ceil(run.right));
    run.colour = {grey[k], grey[k], grey[k]};
    run.segment = static_cast<std::int32_t>(k);
    r.runs.push_back(run);
  }
  return r;
}

TEST(ScanlineMatcher, RecoversAShiftOfEveryEdge) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uw(3, 20);
  std::uniform_real_distribution<float> ug(0, 255);
  std::vector<double> widths;
  std::vector<float> grey;
  for (int k = 0; k < 30; ++k) {
    widths.push_back(uw(rng));
    grey.push_back(ug(rng));
  }
  const double d = 7.25;
  std::vector<SampledRow> l{MakeRow(0, 40.0, widths, grey)}, r{MakeRow(0, 40.0 - d, widths, grey)};
  ScanlineOptions o;
  o.w_census = 0;  // the rows carry no census
  ScanlineStats st;
  auto m = MatchScanlines(l, r, o, &st);
  ASSERT_EQ(m.size(), 1u);
  ASSERT_EQ(m[0].size(), 29u);  // every internal edge
  for (std::size_t k = 0; k < m[0].size(); ++k) {
    EXPECT_EQ(m[0][k].edge, static_cast<int>(k));
    EXPECT_EQ(m[0][k].right_edge, static_cast<int>(k));
    EXPECT_NEAR(m[0][k].disparity, d, 1e-5);
  }
  EXPECT_EQ(st.matched, 29);
  EXPECT_EQ(st.left_edges, 29);
}

TEST(ScanlineMatcher, AnOccludedRunStaysUnmatchedAndTheRestIsRight) {
  // Left row has an extra run (seen only by the left camera) in the middle.
  std::vector<double> w{10, 12, 9, 14, 11, 8, 13, 10};
  std::vector<float> g{20, 200, 60, 180, 90, 240, 30, 150};
  std::vector<double> wl = w;
  std::vector<float> gl = g;
  wl.insert(wl.begin() + 4, 6.0);
  gl.insert(gl.begin() + 4, 120.0f);
  std::vector<SampledRow> l{MakeRow(3, 30.0, wl, gl)}, r{MakeRow(3, 30.0 - 5.0, w, g)};
  ScanlineOptions o;
  o.w_census = 0;
  auto m = MatchScanlines(l, r, o);
  int exact = 0, shifted = 0;
  for (const EdgeMatch& e : m[0]) {
    exact += std::abs(e.disparity - 5.0f) < 1e-4f;
    shifted += std::abs(e.disparity - 11.0f) < 1e-4f;
  }
  EXPECT_GE(exact, 3);    // edges 0..2 left of the insertion (edge 3 touches it)
  EXPECT_GE(shifted, 3);  // edges right of it moved by the inserted width
  for (const EdgeMatch& e : m[0]) {
    // Every match is either the shift itself or the shift plus the inserted width.
    EXPECT_TRUE(std::abs(e.disparity - 5.0f) < 1e-4f || std::abs(e.disparity - 11.0f) < 1e-4f) << e.disparity;
  }
}

TEST(ScanlineMatcher, CandidatesAreCountedInEdges) {
  // The true match is 600 px away behind 6 other edges: found with 10
  // candidates, impossible with 3. (A chain of several edges, since a lone
  // match never pays for its chain start.)
  std::vector<SampledRow> l{MakeRow(0, 1000.0, {10, 10, 10, 10}, {50, 200, 120, 20})};
  SampledRow r = MakeRow(0, 400.0, {10, 10, 10, 10}, {50, 200, 120, 20});
  SampledRow decoys = MakeRow(0, 900.0, {8, 8, 8, 8, 8, 8}, {10, 90, 170, 250, 130, 30});
  SampledRow merged;
  merged.y = 0;
  for (const RowRun& run : r.runs) merged.runs.push_back(run);
  for (const RowRun& run : decoys.runs) merged.runs.push_back(run);
  std::vector<SampledRow> rr{merged};
  ScanlineOptions o;
  o.w_census = 0;
  o.candidates = 10;
  auto m = MatchScanlines(l, rr, o);
  ASSERT_FALSE(m[0].empty());
  EXPECT_NEAR(m[0][0].disparity, 600.0f, 1e-3f);
  o.candidates = 3;
  m = MatchScanlines(l, rr, o);
  for (const EdgeMatch& e : m[0]) EXPECT_GT(std::abs(e.disparity - 600.0f), 1.0f);
}

TEST(ScanlineMatcher, PixelBoundsLimitTheSearch) {
  std::vector<SampledRow> l{MakeRow(0, 100.0, {10, 10, 10}, {50, 200, 90})};
  std::vector<SampledRow> r{MakeRow(0, 70.0, {10, 10, 10}, {50, 200, 90})};
  ScanlineOptions o;
  o.w_census = 0;
  o.max_disparity = 20;
  EXPECT_TRUE(MatchScanlines(l, r, o)[0].empty());  // d = 30 is out of range
  o.max_disparity = 40;
  EXPECT_EQ(MatchScanlines(l, r, o)[0].size(), 2u);
}

// The cost model of MatchScanlines written out (docs in the header): used by
// brute force over every feasible matching of tiny rows.
double ModelCost(const std::vector<SampledRow>& l, const std::vector<SampledRow>& r,
                 const std::vector<std::pair<int, int>>& m, const ScanlineOptions& o) {
  const auto& lr = l[0].runs;
  const auto& rr = r[0].runs;
  const int nl = static_cast<int>(lr.size()) - 1;
  auto pos_l = [&](int i) { return static_cast<double>(lr[static_cast<std::size_t>(i)].right); };
  auto pos_r = [&](int j) { return static_cast<double>(rr[static_cast<std::size_t>(j)].right); };
  auto colour = [&](int i, int j) {
    const double dl = std::abs(lr[static_cast<std::size_t>(i)].colour[0] - rr[static_cast<std::size_t>(j)].colour[0]);
    const double dr =
        std::abs(lr[static_cast<std::size_t>(i) + 1].colour[0] - rr[static_cast<std::size_t>(j) + 1].colour[0]);
    const double t = o.colour_tolerance;
    return 0.5 * std::min(1.0, std::min(dl, dr) / t) + 0.5 * std::min(1.0, std::max(dl, dr) / t);
  };
  if (m.empty()) return o.gap_cost * nl;
  double c = o.gap_cost * m.front().first + o.w_smooth;
  for (std::size_t k = 0; k < m.size(); ++k) {
    c += colour(m[k].first, m[k].second);
    if (k == 0) continue;
    const int di = m[k].first - m[k - 1].first - 1, dj = m[k].second - m[k - 1].second - 1;
    if (di <= o.max_skip && dj >= 0 && dj <= o.max_skip) {
      const double dd = (pos_l(m[k].first) - pos_r(m[k].second)) - (pos_l(m[k - 1].first) - pos_r(m[k - 1].second));
      c += o.gap_cost * (di + dj) + o.w_smooth * std::min(std::abs(dd), o.smooth_tolerance) / o.smooth_tolerance;
    } else if (di >= o.max_skip + 1) {
      c += o.gap_cost * di + o.w_smooth;  // restart
    } else {
      return std::numeric_limits<double>::infinity();  // not expressible
    }
  }
  return c + o.gap_cost * (nl - 1 - m.back().first);
}

TEST(ScanlineMatcher, DynamicProgrammeFindsTheMinimumOfItsCostModel) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    std::uniform_int_distribution<int> nlw(2, 6), nrw(2, 7);
    std::uniform_real_distribution<double> uw(2, 9);
    std::uniform_real_distribution<float> ug(0, 255);
    std::vector<double> wl, wr;
    std::vector<float> gl, gr;
    const int nl = nlw(rng), nr = nrw(rng);
    for (int k = 0; k < nl; ++k) {
      wl.push_back(uw(rng));
      gl.push_back(ug(rng));
    }
    for (int k = 0; k < nr; ++k) {
      wr.push_back(uw(rng));
      gr.push_back(trial % 2 ? gl[static_cast<std::size_t>(k % nl)] + 5.0f : ug(rng));
    }
    std::vector<SampledRow> l{MakeRow(0, 20.0, wl, gl)}, r{MakeRow(0, 12.0, wr, gr)};
    ScanlineOptions o;
    o.w_census = 0;
    o.candidates = 1 + trial % 4;
    o.max_skip = trial % 3;
    o.gap_cost = 0.2 + 0.1 * (trial % 5);
    auto got = MatchScanlines(l, r, o);
    std::vector<std::pair<int, int>> gm;
    for (const EdgeMatch& e : got[0]) gm.emplace_back(e.edge, e.right_edge);
    const double got_cost = ModelCost(l, r, gm, o);
    // Brute force: every left edge unmatched or matched to one of its candidates.
    const int el = nl - 1, er = nr - 1;
    std::vector<std::vector<int>> cand(static_cast<std::size_t>(el));
    for (int i = 0; i < el; ++i) {
      const double p = l[0].runs[static_cast<std::size_t>(i)].right;
      std::vector<int> js;
      for (int j = er - 1; j >= 0 && static_cast<int>(js.size()) < o.candidates; --j)
        if (r[0].runs[static_cast<std::size_t>(j)].right <= p - (o.min_disparity - o.slack)) js.push_back(j);
      cand[static_cast<std::size_t>(i)] = js;
    }
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::pair<int, int>> cur;
    std::function<void(int)> rec = [&](int i) {
      if (i == el) {
        best = std::min(best, ModelCost(l, r, cur, o));
        return;
      }
      rec(i + 1);
      for (int j : cand[static_cast<std::size_t>(i)]) {
        cur.emplace_back(i, j);
        rec(i + 1);
        cur.pop_back();
      }
    };
    rec(0);
    EXPECT_NEAR(got_cost, best, 1e-9) << "trial " << trial;
  }
}

TEST(ScanlineMatcher, ColourStatisticsAreMatched) {
  std::vector<SampledRow> l{MakeRow(0, 0.0, {10, 20, 30}, {40, 120, 200})};
  std::vector<SampledRow> r{MakeRow(0, 0.0, {10, 20, 30}, {0.5f * 40 + 30, 0.5f * 120 + 30, 0.5f * 200 + 30})};
  MatchColourStatistics(l, &r);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(r[0].runs[k].colour[0], l[0].runs[k].colour[0], 1e-3) << k;
}

TEST(ScanlineMatcher, ExtractSampledRowsMeasuresTheImage) {
  // Vertical stripes 0..9 | 10..24 | 25..39 with ramps at the boundaries.
  Image<std::uint8_t> img(40, 12, 3);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 40; ++x) {
      const std::uint8_t v = x < 10 ? 30 : (x < 25 ? 200 : 90);
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<std::uint8_t>(v + c);
    }
  SegmenterOptions so;
  so.keep_spans = true;
  so.colour = true;
  so.smoothing = 0;
  Segmentation seg = SegmentImage(img.view(), so);
  auto rows = ExtractSampledRows(seg.segments, img.view(), 4, 1, 1.0);
  ASSERT_EQ(rows.size(), 3u);  // y = 1, 5, 9
  for (const SampledRow& r : rows) {
    ASSERT_EQ(r.runs.size(), 3u);
    EXPECT_EQ(r.runs[0].x0, 0);
    EXPECT_EQ(r.runs[2].x1, 40);
    EXPECT_FLOAT_EQ(r.runs[1].colour[0], 200.0f);
    EXPECT_FLOAT_EQ(r.runs[1].colour[2], 202.0f);
    EXPECT_FLOAT_EQ(r.runs[0].left, -0.5f);
    EXPECT_FLOAT_EQ(r.runs[2].right, 39.5f);
    // A step edge is crossed half-way between the two pixels.
    EXPECT_FLOAT_EQ(r.runs[0].right, 9.5f);
    EXPECT_FLOAT_EQ(r.runs[1].left, 9.5f);
  }
  seg.segments[0].spans.clear();
  EXPECT_THROW(ExtractSampledRows(seg.segments, img.view(), 4, 1, 1.0), InvalidArgument);
  EXPECT_THROW(ExtractSampledRows({}, img.view(), 0, 0, 1.0), InvalidArgument);
}

// Runs arrive in closing order: FinishSampledRows puts a tiling in x order
// (the same result as from sorted input) and names a row that does not tile.
TEST(ScanlineMatcher, FinishSampledRowsOrdersRunsAndRefusesRowsThatDoNotTile) {
  Image<std::uint8_t> img(20, 3, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 20; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<std::uint8_t>(10 * x + c + y);
  auto run = [](int x0, int x1, int seg) {
    RowRun r;
    r.x0 = x0;
    r.x1 = x1;
    r.left = static_cast<float>(x0) - 0.5f;
    r.right = static_cast<float>(x1) - 0.5f;
    r.segment = seg;
    return r;
  };
  const std::vector<RowRun> sorted = {run(0, 3, 0), run(3, 4, 1), run(4, 11, 2), run(11, 19, 3), run(19, 20, 4)};
  auto finish = [&](std::vector<RowRun> runs) {
    std::vector<SampledRow> rows = MakeSampledRows(std::vector<std::int32_t>{1});
    rows[0].runs = std::move(runs);
    FinishSampledRows(img.view(), 1.0, false, &rows);
    return rows[0].runs;
  };
  const std::vector<RowRun> want = finish(sorted);
  for (const std::vector<int>& order : {std::vector<int>{4, 2, 0, 3, 1}, std::vector<int>{1, 0, 4, 3, 2}}) {
    std::vector<RowRun> shuffled;
    for (int k : order) shuffled.push_back(sorted[static_cast<std::size_t>(k)]);
    const std::vector<RowRun> got = finish(shuffled);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].x0, want[k].x0);
      EXPECT_EQ(got[k].segment, want[k].segment);
      EXPECT_EQ(got[k].colour, want[k].colour);
      EXPECT_EQ(got[k].edge_census, want[k].edge_census);
    }
  }
  auto bad = [&](std::vector<RowRun> runs) { EXPECT_THROW(finish(std::move(runs)), InvalidArgument); };
  bad({run(0, 3, 0), run(4, 20, 1)});                 // gap
  bad({run(0, 5, 0), run(3, 20, 1)});                 // overlap
  bad({run(0, 5, 0), run(0, 5, 1), run(5, 20, 2)});   // the same run twice
  bad({run(5, 20, 1), run(0, 5, 0), run(10, 12, 2)}); // one run inside another
  bad({run(0, 12, 0)});                               // ends before the width
  bad({run(0, 12, 0), run(12, 21, 1)});               // beyond the width
  bad({run(-1, 12, 0), run(12, 20, 1)});              // before 0
  bad({run(0, 12, 0), run(12, 12, 1), run(12, 20, 2)});  // empty run
}

TEST(ScanlineMatcher, SampledRowPositionsAreEvenAndTheSameCountAtEveryHeight) {
  for (int h : {1, 2, 7, 239, 240, 241, 479, 496, 992, 1984, 4156}) {
    for (int n : {1, 3, 240}) {
      const std::vector<std::int32_t> ys = SampledRowPositions(h, n);
      ASSERT_EQ(ys.size(), static_cast<std::size_t>(std::min(h, n))) << h << " " << n;
      for (std::size_t k = 0; k < ys.size(); ++k) {
        EXPECT_GE(ys[k], 0);
        EXPECT_LT(ys[k], h);
        if (k > 0) {
          EXPECT_GT(ys[k], ys[k - 1]);
        }
        // Centred in its share of the height: |y - (k + 0.5) h / n| < 1.
        const double centre = (static_cast<double>(k) + 0.5) * h / static_cast<double>(ys.size());
        EXPECT_LT(std::abs(ys[k] - centre), 1.0) << h << " " << n << " " << k;
      }
    }
  }
  EXPECT_EQ(SampledRowPositions(5, 240), (std::vector<std::int32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(SampledRowPositions(12, 3), (std::vector<std::int32_t>{2, 6, 10}));
  EXPECT_THROW(SampledRowPositions(0, 3), InvalidArgument);
  EXPECT_THROW(SampledRowPositions(10, 0), InvalidArgument);
  EXPECT_THROW(MakeSampledRows(std::vector<std::int32_t>{3, 3}), InvalidArgument);
  EXPECT_THROW(MakeSampledRows(std::vector<std::int32_t>{-1}), InvalidArgument);
}

TEST(ScanlineMatcher, RowsAtPositionsEqualTheStrideRows) {
  SynthOptions so;
  so.width = 160;
  so.height = 120;
  so.seed = 4;
  const SynthScene sc = RenderSynthScene(so);
  SegmenterOptions seg_options;
  seg_options.keep_spans = true;
  seg_options.colour = true;
  const Segmentation seg = SegmentImage(sc.left.view(), seg_options);
  const auto a = ExtractSampledRows(seg.segments, sc.left.view(), 7, 3, 1.0);
  std::vector<std::int32_t> ys;
  for (int y = 3; y < 120; y += 7) ys.push_back(y);
  const auto b = ExtractSampledRows(seg.segments, sc.left.view(), ys, 1.0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t r = 0; r < a.size(); ++r) {
    ASSERT_EQ(a[r].y, b[r].y);
    ASSERT_EQ(a[r].runs.size(), b[r].runs.size());
    for (std::size_t k = 0; k < a[r].runs.size(); ++k) {
      EXPECT_EQ(a[r].runs[k].x0, b[r].runs[k].x0);
      EXPECT_EQ(a[r].runs[k].segment, b[r].runs[k].segment);
      EXPECT_EQ(a[r].runs[k].colour[0], b[r].runs[k].colour[0]);
      EXPECT_EQ(a[r].runs[k].right, b[r].runs[k].right);
    }
  }
  EXPECT_THROW(ExtractSampledRows(seg.segments, sc.left.view(), std::vector<std::int32_t>{5, 120}, 1.0),
               InvalidArgument);
}

TEST(ScanlineMatcher, BadInputs) {
  ScanlineOptions o;
  o.candidates = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  // Upper bounds: edges x candidates states per row, (max_skip + 1)^2 work per cell.
  o.candidates = ScanlineOptions::kMaxCandidates;
  o.max_skip = ScanlineOptions::kMaxSkip;
  EXPECT_NO_THROW(o.Check());
  for (int bad : {ScanlineOptions::kMaxCandidates + 1, 100000000}) {
    o = ScanlineOptions{};
    o.candidates = bad;
    ExpectThrowWith<InvalidArgument>([&] { o.Check(); }, {"ScanlineOptions.candidates", std::to_string(bad), "4096"});
  }
  for (int bad : {-1, ScanlineOptions::kMaxSkip + 1, 100000000}) {
    o = ScanlineOptions{};
    o.max_skip = bad;
    ExpectThrowWith<InvalidArgument>([&] { o.Check(); }, {"ScanlineOptions.max_skip", std::to_string(bad)});
  }
  o = ScanlineOptions{};
  o.smooth_tolerance = 0;
  EXPECT_THROW(o.Check(), InvalidArgument);
  std::vector<SampledRow> a{MakeRow(0, 0, {5, 5}, {1, 2})}, b{MakeRow(1, 0, {5, 5}, {1, 2})};
  EXPECT_THROW(MatchScanlines(a, b, ScanlineOptions{}), InvalidArgument);  // rows differ
  EXPECT_THROW(MatchScanlines(a, {}, ScanlineOptions{}), InvalidArgument);
  for (int threads : {0, kMaxThreads + 1})
    EXPECT_THROW(MatchScanlines(a, a, ScanlineOptions{}, nullptr, threads), InvalidArgument) << threads;
  EXPECT_NO_THROW(MatchScanlines(a, a, ScanlineOptions{}, nullptr, kMaxThreads));
}

}  // namespace
}  // namespace segstereo
