#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <optional>
#include <queue>
#include <random>
#include <set>

#include "segmenter_test_util.hpp"
#include "segstereo/segmenter.hpp"
#include "segstereo/segmenter_reference.hpp"

namespace segstereo {
namespace {

using test::ExpectSameSegments;
using test::Layout;
using test::MakeImage;
using test::TestImage;

// ---------------------------------------------------------------- helpers

enum class Feed { kWhole, kRowPointers, kChunks, kReadingCallback, kPartlyMovingCallback };

// Overwrites every field of a segment a callback was handed (and may change):
// the segmenter must not depend on what its callback left behind.
void Scribble(Segment& s, std::uint32_t seed) {
  const std::int32_t v = static_cast<std::int32_t>(seed % 1000) - 500;
  s.id = s.y0 = s.y1 = s.x_min = s.x_max = s.channels = s.run_count = s.sample_stride = v;
  s.area = s.sum_x = s.sum_y = v;
  s.sum.fill(v);
  s.sum_sq.fill(v);
  s.small = !s.small;
  s.edges.resize(seed % 7, EdgeSample{v, v, v, 0.5f, 0.25f});
  s.earlier_neighbours.resize(seed % 5, v);
  s.spans.resize(seed % 3, Span{v, v, v});
}

// Streams `view` through a LineSegmenter fed as `feed`, collecting the
// segments through a callback (kWhole / kChunks), the pull queue
// (kRowPointers), or a callback that copies the segment it is handed and
// scribbles on it (kReadingCallback: the segmenter reuses the buffers it gets
// back), or moves only some of its vectors out (kPartlyMovingCallback).
std::vector<Segment> Stream(const ImageView& view, const SegmenterOptions& opt, Feed feed,
                            SegmenterStats* stats = nullptr, std::uint32_t chunk_seed = 1) {
  LineSegmenter seg(view.width, view.channels, view.type, opt);
  std::vector<Segment> out;
  std::uint32_t calls = chunk_seed;
  if (feed == Feed::kReadingCallback) {
    seg.SetCallback([&out, &calls](Segment&& s) {
      out.push_back(s);  // a copy
      Scribble(s, calls++);
    });
  } else if (feed == Feed::kPartlyMovingCallback) {
    seg.SetCallback([&out, &calls](Segment&& s) {
      Segment copy = s;
      switch (calls++ % 4) {  // take one vector (or none) by moving, copy the rest
        case 0: copy.edges = std::move(s.edges); break;
        case 1: copy.earlier_neighbours = std::move(s.earlier_neighbours); break;
        case 2: copy.spans = std::move(s.spans); break;
        default: break;
      }
      out.push_back(std::move(copy));
      if (calls % 3 == 0) Scribble(s, calls);
    });
  } else if (feed != Feed::kRowPointers) {
    seg.SetCallback([&out](Segment&& s) { out.push_back(std::move(s)); });
  }
  if (feed == Feed::kWhole || feed == Feed::kReadingCallback || feed == Feed::kPartlyMovingCallback) {
    seg.PushRows(view);
  } else if (feed == Feed::kRowPointers) {
    for (int y = 0; y < view.height; ++y) {
      if (view.type == PixelType::kU8) seg.PushRow(view.row<std::uint8_t>(y));
      else seg.PushRow(view.row<std::uint16_t>(y));
      // Pull part of the way through: the queue hands over what is there so far.
      if (y % 3 == 0)
        for (Segment& s : seg.TakeSegments()) out.push_back(std::move(s));
    }
  } else {
    std::mt19937 rng(chunk_seed);
    for (int y = 0; y < view.height;) {
      const int n = std::min(view.height - y, 1 + static_cast<int>(rng() % 5));
      seg.PushRows(view.rows(y, n));
      y += n;
    }
  }
  seg.Finish();
  for (Segment& s : seg.TakeSegments()) out.push_back(std::move(s));
  if (stats) *stats = seg.stats();
  return out;
}

SegmenterOptions RandomOptions(std::mt19937& rng, bool colour) {
  SegmenterOptions o;
  o.colour = colour;
  o.smoothing = static_cast<int>(rng() % 3);
  o.run_threshold = static_cast<int>(rng() % 40);
  o.step_threshold = static_cast<int>(rng() % 60);
  o.link_threshold = static_cast<int>(rng() % 40);
  o.connectivity = rng() % 2 ? 8 : 4;
  o.edge_samples = 2 + static_cast<int>(rng() % 4);
  o.min_segment_area = static_cast<int>(rng() % 8);
  o.keep_spans = rng() % 2 == 0;
  o.absorb_transitions = rng() % 4 != 0;
  o.neighbours = rng() % 8 != 0;
  o.second_moments = rng() % 4 != 0;
  return o;
}

std::string Describe(const ImageView& v, const SegmenterOptions& o) {
  return v.Describe() + " stride " + std::to_string(v.stride) + " colour " + std::to_string(o.colour) +
         " smoothing " + std::to_string(o.smoothing) + " T_run " + std::to_string(o.run_threshold) + " T_step " +
         std::to_string(o.step_threshold) + " T_link " + std::to_string(o.link_threshold) + " conn " +
         std::to_string(o.connectivity) + " K " + std::to_string(o.edge_samples) + " spans " +
         std::to_string(o.keep_spans) + " absorb " + std::to_string(o.absorb_transitions) + " neighbours " +
         std::to_string(o.neighbours) + " second_moments " + std::to_string(o.second_moments) + " input_max " +
         std::to_string(o.input_max);
}

// The fast path (whole image, with labels) against the reference: every field.
void ExpectMatchesReference(const ImageView& view, const SegmenterOptions& opt) {
  const std::string what = Describe(view, opt);
  const Segmentation ref = SegmentImageReference(view, opt);
  const Segmentation got = SegmentImage(view, opt, true);
  ASSERT_EQ(got.channels, ref.channels) << what;
  ExpectSameSegments(got.segments, ref.segments, what);
  ASSERT_TRUE(got.labels == ref.labels) << what;
  // A callback that only reads the segments (the segmenter then reuses their buffers).
  ExpectSameSegments(Stream(view, opt, Feed::kReadingCallback), ref.segments, what + " reading callback");
}

// Properties of a segmentation that must hold whatever the thresholds:
// partition, connectivity, descriptors and adjacency from the label image.
void ExpectConsistent(const ImageView& view, const SegmenterOptions& opt, const Segmentation& seg) {
  const std::string what = Describe(view, opt);
  const int w = view.width, h = view.height;
  const LabelImage& lab = seg.labels;
  const std::size_t n = seg.segments.size();
  ASSERT_EQ(lab.width(), w);
  ASSERT_EQ(lab.height(), h);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seg.segments[i].id, static_cast<int>(i)) << what;
  // Every pixel in exactly one segment (labels are a valid id), areas add up.
  std::vector<std::int64_t> area(n, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int l = lab.at(x, y);
      ASSERT_GE(l, 0) << what;
      ASSERT_LT(l, static_cast<int>(n)) << what;
      ++area[static_cast<std::size_t>(l)];
    }
  // Descriptors recomputed from the labels and the work image.
  const Image<std::uint16_t> work = FilterImageReference(view, opt.colour, opt.smoothing);
  const int nc = work.channels();
  struct Acc {
    std::int64_t area = 0, sx = 0, sy = 0;
    std::int64_t sum[3] = {}, sq[3] = {};
    int y0 = 1 << 30, y1 = -1, x0 = 1 << 30, x1 = -1;
    std::map<int, std::pair<int, int>> rows;  // y -> leftmost, rightmost pixel
  };
  std::vector<Acc> acc(n);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Acc& a = acc[static_cast<std::size_t>(lab.at(x, y))];
      ++a.area;
      a.sx += x;
      a.sy += y;
      for (int c = 0; c < nc; ++c) {
        a.sum[c] += work.at(x, y, c);
        a.sq[c] += std::int64_t{work.at(x, y, c)} * work.at(x, y, c);
      }
      a.y0 = std::min(a.y0, y);
      a.y1 = std::max(a.y1, y);
      a.x0 = std::min(a.x0, x);
      a.x1 = std::max(a.x1, x);
      auto it = a.rows.find(y);
      if (it == a.rows.end()) a.rows[y] = {x, x};
      else it->second.second = x;
    }
  int last_y1 = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const Segment& s = seg.segments[i];
    const Acc& a = acc[i];
    ASSERT_EQ(s.area, a.area) << what << " segment " << i;
    ASSERT_EQ(s.sum_x, a.sx) << what << " segment " << i;
    ASSERT_EQ(s.sum_y, a.sy) << what << " segment " << i;
    for (int c = 0; c < nc; ++c) {
      ASSERT_EQ(s.sum[static_cast<std::size_t>(c)], a.sum[c]) << what << " segment " << i;
      ASSERT_EQ(s.sum_sq[static_cast<std::size_t>(c)], opt.second_moments ? a.sq[c] : 0) << what << " segment " << i;
    }
    ASSERT_EQ(s.y0, a.y0) << what;
    ASSERT_EQ(s.y1, a.y1) << what;
    ASSERT_EQ(s.x_min, a.x0) << what;
    ASSERT_EQ(s.x_max, a.x1) << what;
    ASSERT_EQ(s.small, s.area < opt.min_segment_area) << what;
    ASSERT_GE(s.run_count, static_cast<int>(a.rows.size())) << what;  // at least one run per row
    ASSERT_LE(s.run_count, s.area) << what;
    // Rows are contiguous (segments are connected through consecutive rows).
    ASSERT_EQ(static_cast<int>(a.rows.size()), s.y1 - s.y0 + 1) << what;
    // Emission order: by last row.
    ASSERT_GE(s.y1, last_y1) << what;
    last_y1 = s.y1;
    // Edge samples: exactly the rows that are multiples of the stride, the
    // stride is the smallest power of two giving at most 2K of them, and the
    // sample's pixels are the row's extremes with the sub-pixel boundary
    // within the pixel pair it separates.
    if (opt.edge_samples == 0) {  // no samples at all
      ASSERT_EQ(s.sample_stride, 0) << what;
      ASSERT_TRUE(s.edges.empty()) << what;
      continue;
    }
    int count = 0;
    for (int y = s.y0; y <= s.y1; ++y) count += y % s.sample_stride == 0;
    ASSERT_LE(count, 2 * opt.edge_samples) << what;
    if (s.sample_stride > 1) {
      int half = 0;
      for (int y = s.y0; y <= s.y1; ++y) half += y % (s.sample_stride / 2) == 0;
      ASSERT_GT(half, 2 * opt.edge_samples) << what;
    }
    ASSERT_EQ(static_cast<int>(s.edges.size()), count) << what;
    for (const EdgeSample& e : s.edges) {
      ASSERT_EQ(e.y % s.sample_stride, 0) << what;
      const auto& row = a.rows.at(e.y);
      ASSERT_EQ(e.x_left, row.first) << what;
      ASSERT_EQ(e.x_right, row.second) << what;
      ASSERT_GE(e.left, static_cast<float>(e.x_left) - 1.f) << what;
      ASSERT_LE(e.left, static_cast<float>(e.x_left)) << what;
      ASSERT_GE(e.right, static_cast<float>(e.x_right)) << what;
      ASSERT_LE(e.right, static_cast<float>(e.x_right) + 1.f) << what;
    }
    for (std::size_t e = 1; e < s.edges.size(); ++e) ASSERT_LT(s.edges[e - 1].y, s.edges[e].y) << what;
  }
  // Connectivity: a flood fill under the configured connectivity from one
  // pixel of each segment reaches all of its pixels.
  {
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    std::vector<int> filled(n, 0);
    const int ext = opt.connectivity == 8 ? 1 : 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t at = static_cast<std::size_t>(y) * w + x;
        if (seen[at]) continue;
        const int l = lab.at(x, y);
        ASSERT_EQ(filled[static_cast<std::size_t>(l)], 0) << what << ": segment " << l << " is not connected";
        std::queue<std::pair<int, int>> q;
        q.push({x, y});
        seen[at] = 1;
        int cnt = 0;
        while (!q.empty()) {
          const auto [px, py] = q.front();
          q.pop();
          ++cnt;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (dx == 0 && dy == 0) continue;
              if (dy != 0 && dx != 0 && !ext) continue;
              const int nx = px + dx, ny = py + dy;
              if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
              const std::size_t na = static_cast<std::size_t>(ny) * w + nx;
              if (seen[na] || lab.at(nx, ny) != l) continue;
              seen[na] = 1;
              q.push({nx, ny});
            }
        }
        filled[static_cast<std::size_t>(l)] = cnt;
        ASSERT_EQ(cnt, seg.segments[static_cast<std::size_t>(l)].area) << what << ": segment " << l
                                                                        << " is not connected";
      }
  }
  // Adjacency: symmetrised earlier_neighbours == pairs of touching pixels.
  std::set<std::pair<int, int>> expect, got;
  const int ext = opt.connectivity == 8 ? 1 : 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int a = lab.at(x, y);
      const auto touch = [&](int b) {
        if (a != b) expect.insert({std::min(a, b), std::max(a, b)});
      };
      if (x > 0) touch(lab.at(x - 1, y));
      if (y > 0)
        for (int dx = -ext; dx <= ext; ++dx)
          if (x + dx >= 0 && x + dx < w) touch(lab.at(x + dx, y - 1));
    }
  for (const Segment& s : seg.segments) {
    ASSERT_TRUE(std::is_sorted(s.earlier_neighbours.begin(), s.earlier_neighbours.end())) << what;
    ASSERT_EQ(std::adjacent_find(s.earlier_neighbours.begin(), s.earlier_neighbours.end()),
              s.earlier_neighbours.end())
        << what;
    for (const int e : s.earlier_neighbours) {
      ASSERT_LT(e, s.id) << what;
      got.insert({e, s.id});
    }
  }
  if (opt.neighbours) ASSERT_EQ(got, expect) << what;
  else ASSERT_TRUE(got.empty()) << what << ": neighbours off, yet lists were filled";
}

// Structured test pictures (grey or colour, value in 0..255).
using Picture = std::function<int(int, int, int)>;

struct Named {
  std::string name;
  int w, h;
  Picture f;
};

std::vector<Named> StructuredPictures() {
  std::vector<Named> p;
  p.push_back({"vertical stripes", 37, 23, [](int x, int, int c) { return (x / 3) % 2 ? 200 - 10 * c : 40 + 5 * c; }});
  p.push_back({"horizontal stripes", 29, 31, [](int, int y, int) { return (y / 2) % 2 ? 220 : 30; }});
  p.push_back({"diagonal stripes", 41, 27, [](int x, int y, int c) { return ((x + y) / 2) % 2 ? 180 + c : 60; }});
  p.push_back({"checkerboard 1", 17, 13, [](int x, int y, int) { return (x + y) % 2 ? 255 : 0; }});
  p.push_back({"checkerboard 4", 40, 33, [](int x, int y, int c) { return ((x / 4) + (y / 4)) % 2 ? 250 : 10 + 30 * c; }});
  p.push_back({"nested rings", 61, 57, [](int x, int y, int c) {
                 const double r = std::hypot(x - 30.0, y - 28.0);
                 return (static_cast<int>(r) / 4) % 2 ? 230 - 20 * c : 20 + 20 * c;
               }});
  // U shapes open to the top: the two arms are separate segments until the
  // bottom bar joins them, late and nested.
  p.push_back({"nested U", 64, 48, [](int x, int y, int) {
                 for (int k = 0; k < 4; ++k) {
                   const int l = 4 + 7 * k, r = 59 - 7 * k, b = 44 - 6 * k;
                   const bool arm = (x >= l && x < l + 3) || (x > r - 3 && x <= r);
                   if ((arm && y <= b) || (y > b - 3 && y <= b && x >= l && x <= r)) return k % 2 ? 90 : 200;
                 }
                 return 20;
               }});
  p.push_back({"comb", 50, 40, [](int x, int y, int) { return (y > 34 || (x % 4) == 0) ? 240 : 15; }});
  p.push_back({"inverted comb", 50, 40, [](int x, int y, int) { return (y < 5 || (x % 5) == 0) ? 240 : 15; }});
  p.push_back({"spiral", 63, 63, [](int x, int y, int) {
                 const double dx = x - 31.0, dy = y - 31.0;
                 const double r = std::hypot(dx, dy), a = std::atan2(dy, dx);
                 const double t = r - 4.0 * a / 3.14159265;
                 return static_cast<int>(std::floor(t / 4.0)) % 2 ? 210 : 35;
               }});
  p.push_back({"gradient", 45, 30, [](int x, int y, int c) { return 3 * x + 2 * y + 7 * c; }});
  p.push_back({"noise", 33, 29, [](int x, int y, int c) { return static_cast<int>(test::Hash(5, x, y, c) % 256); }});
  p.push_back({"low noise", 47, 35, [](int x, int y, int c) {
                 return 120 + static_cast<int>(test::Hash(9, x, y, c) % 9) - 4 + (x > 20 ? 60 : 0);
               }});
  return p;
}

// ---------------------------------------------------------------- rules by hand

Segmentation SegmentU8(int w, int h, const std::vector<int>& pixels, const SegmenterOptions& opt) {
  auto img = MakeImage(w, h, 1, PixelType::kU8, Layout::kContiguous,
                       [&](int x, int y, int) { return pixels[static_cast<std::size_t>(y * w + x)]; });
  return SegmentImage(img.view, opt, true);
}

SegmenterOptions Plain() {
  SegmenterOptions o;
  o.absorb_transitions = false;
  o.smoothing = 0;
  o.run_threshold = 255;
  o.step_threshold = 255;
  o.link_threshold = 255;
  o.min_segment_area = 0;
  return o;
}

TEST(SegmenterRules, RunBreaksOnTheMeanTest) {
  // [0 10 20]: pixel 1: |10*1 - 0| = 10; pixel 2: |20*2 - 10| = 30 against T*2.
  SegmenterOptions o = Plain();
  o.run_threshold = 9;  // 10 > 9: breaks at x=1, then |20 - 10| = 10 > 9 breaks at x=2
  EXPECT_EQ(SegmentU8(3, 1, {0, 10, 20}, o).segments.size(), 3u);
  o.run_threshold = 10;  // 10 <= 10 continues; 30 > 20 breaks
  auto s = SegmentU8(3, 1, {0, 10, 20}, o);
  ASSERT_EQ(s.segments.size(), 2u);
  EXPECT_EQ(s.segments[0].area, 2);
  o.run_threshold = 15;  // 30 <= 30: one run
  EXPECT_EQ(SegmentU8(3, 1, {0, 10, 20}, o).segments.size(), 1u);
}

TEST(SegmenterRules, RunBreaksOnTheStepTest) {
  SegmenterOptions o = Plain();
  o.step_threshold = 4;
  EXPECT_EQ(SegmentU8(5, 1, {0, 4, 8, 12, 16}, o).segments.size(), 1u);  // every step is 4
  o.step_threshold = 3;
  EXPECT_EQ(SegmentU8(5, 1, {0, 4, 8, 12, 16}, o).segments.size(), 5u);
}

TEST(SegmenterRules, LinkTestIsExactAtTheThreshold) {
  // Run means 100 and 106 (4 pixels each): |424*4 - 400*4| = 96 vs T_link*16.
  SegmenterOptions o = Plain();
  o.link_threshold = 6;
  const std::vector<int> px = {100, 100, 100, 100, 106, 106, 106, 106};
  auto linked = SegmentU8(4, 2, px, o);
  EXPECT_EQ(linked.segments.size(), 1u);
  o.link_threshold = 5;
  auto split = SegmentU8(4, 2, px, o);
  ASSERT_EQ(split.segments.size(), 2u);
  // The upper one closes first (after row 1), the lower one at the end.
  EXPECT_EQ(split.segments[0].y0, 0);
  EXPECT_EQ(split.segments[1].y0, 1);
  EXPECT_EQ(split.segments[1].earlier_neighbours, std::vector<std::int32_t>{0});
  EXPECT_TRUE(split.segments[0].earlier_neighbours.empty());
}

TEST(SegmenterRules, DescriptorAndSubPixelEdgesOfTwoRuns) {
  SegmenterOptions o = Plain();
  o.run_threshold = 5;
  auto s = SegmentU8(6, 1, {10, 10, 10, 50, 50, 50}, o);
  ASSERT_EQ(s.segments.size(), 2u);
  const Segment& a = s.segments[0];
  const Segment& b = s.segments[1];
  EXPECT_EQ(a.x_min, 0);
  EXPECT_EQ(a.x_max, 2);
  EXPECT_EQ(b.x_min, 3);
  EXPECT_EQ(a.sum[0], 30);
  EXPECT_EQ(a.sum_sq[0], 300);
  EXPECT_EQ(a.sum_x, 3);
  EXPECT_EQ(b.sum_x, 12);
  ASSERT_EQ(a.edges.size(), 1u);
  EXPECT_EQ(a.edges[0].left, -0.5f);   // image border
  EXPECT_EQ(a.edges[0].right, 2.5f);   // mid = 30, halfway between 10 and 50
  EXPECT_EQ(b.edges[0].left, 2.5f);
  EXPECT_EQ(b.edges[0].right, 5.5f);
  EXPECT_EQ(b.earlier_neighbours, std::vector<std::int32_t>{0});
  // Asymmetric: runs [10 10 30 | 50 50 50] with T_run large enough for 30 in run A.
  o.run_threshold = 12;
  auto t = SegmentU8(6, 1, {10, 10, 22, 50, 50, 50}, o);
  ASSERT_EQ(t.segments.size(), 2u);
  // mean A = 14, mean B = 50, mid = 32; g_a = 22, g_b = 50: t = 10/28.
  EXPECT_EQ(t.segments[0].edges[0].right, static_cast<float>(2.0 + 10.0 / 28.0));
}

TEST(SegmenterRules, FourAndEightConnectivity) {
  // A diagonal line of bright pixels on black: 8-connectivity joins it.
  std::vector<int> px(16, 0);
  for (int i = 0; i < 4; ++i) px[static_cast<std::size_t>(i * 4 + i)] = 200;
  SegmenterOptions o = Plain();
  o.run_threshold = 10;
  o.link_threshold = 10;
  o.connectivity = 4;
  auto four = SegmentU8(4, 4, px, o);
  o.connectivity = 8;
  auto eight = SegmentU8(4, 4, px, o);
  std::set<int> diag4, diag8;
  for (int i = 0; i < 4; ++i) {
    diag4.insert(four.labels.at(i, i));
    diag8.insert(eight.labels.at(i, i));
  }
  EXPECT_EQ(diag4.size(), 4u);
  EXPECT_EQ(diag8.size(), 1u);
}

TEST(SegmenterRules, UShapeMergesIntoOneSegmentAndClosesOnce) {
  // Two arms joined by the bottom row: one segment, closed at the end.
  const std::vector<int> px = {9, 0, 0, 9,  //
                               9, 0, 0, 9,  //
                               9, 9, 9, 9};
  SegmenterOptions o = Plain();
  o.run_threshold = 2;
  o.link_threshold = 2;
  auto s = SegmentU8(4, 3, px, o);
  ASSERT_EQ(s.segments.size(), 2u);
  // The black hole closes after row 2 (it has no run there), the U at finish.
  EXPECT_EQ(s.segments[0].area, 4);
  EXPECT_EQ(s.segments[1].area, 8);
  EXPECT_EQ(s.segments[1].run_count, 5);
  EXPECT_EQ(s.segments[1].earlier_neighbours, std::vector<std::int32_t>{0});
  ASSERT_EQ(s.segments[1].edges.size(), 3u);
  EXPECT_EQ(s.segments[1].edges[0].x_left, 0);
  EXPECT_EQ(s.segments[1].edges[0].x_right, 3);  // over both arms of row 0
}

TEST(SegmenterRules, EmissionOrderWithinARowIsByLeftmostRun) {
  // Three columns of different intensity end at row 0; the row below is one
  // different run: they close together, ordered by x.
  const std::vector<int> px = {200, 100, 50,  //
                               0,   0,   0};
  SegmenterOptions o = Plain();
  o.run_threshold = 1;
  o.link_threshold = 1;
  auto s = SegmentU8(3, 2, px, o);
  ASSERT_EQ(s.segments.size(), 4u);
  EXPECT_EQ(s.segments[0].x_min, 0);
  EXPECT_EQ(s.segments[1].x_min, 1);
  EXPECT_EQ(s.segments[2].x_min, 2);
  EXPECT_EQ(s.segments[3].y0, 1);
  EXPECT_EQ(s.segments[3].earlier_neighbours, (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(s.segments[1].earlier_neighbours, std::vector<std::int32_t>{0});
}

TEST(SegmenterRules, Uint16ThresholdsScaleWithInputMax) {
  // The same picture in 8 bits, in 16 bits (x257) and in 12 bits (x16 with
  // input_max 4095) gives the same segmentation when the thresholds divide evenly.
  const auto f = test::BlobsAndNoise(11, 40, 30, 255, 6);
  auto a = MakeImage(40, 30, 1, PixelType::kU8, Layout::kContiguous, f);
  auto b = MakeImage(40, 30, 1, PixelType::kU16, Layout::kContiguous, [&](int x, int y, int c) { return f(x, y, c) * 257; });
  SegmenterOptions o;
  o.smoothing = 0;
  o.run_threshold = 10;
  o.step_threshold = 20;
  o.link_threshold = 5;
  auto sa = SegmentImage(a.view, o, true);
  auto sb = SegmentImage(b.view, o, true);
  EXPECT_GT(sa.segments.size(), 3u);
  EXPECT_TRUE(sa.labels == sb.labels);
  // 12-bit data: x16 and input_max = 4095: T scales to round(T * 4095 / 255) = 16.06 T,
  // which differs from 16 T, so only compare against the reference there.
  auto c = MakeImage(40, 30, 1, PixelType::kU16, Layout::kContiguous, [&](int x, int y, int ch) { return f(x, y, ch) * 16; });
  o.input_max = 4095;
  ExpectMatchesReference(c.view, o);
  o.input_max = 300;
  EXPECT_THROW(SegmentImage(a.view, o), InvalidArgument);  // above 255 for uint8
}

// ---------------------------------------------------------------- against the reference

TEST(SegmenterVsReference, RandomImagesOfAwkwardSizes) {
  std::mt19937 rng(12345);
  const int sizes[][2] = {{1, 1}, {1, 9}, {9, 1}, {2, 2}, {3, 5}, {17, 11}, {31, 7}, {8, 33}, {40, 26}};
  int cases = 0;
  for (const auto& sz : sizes)
    for (const PixelType type : {PixelType::kU8, PixelType::kU16})
      for (const int channels : {1, 3, 4})
        for (const Layout layout : {Layout::kContiguous, Layout::kPadded, Layout::kFlipped})
          for (int rep = 0; rep < 2; ++rep) {
            const bool colour = (rng() % 2) == 0;
            SegmenterOptions o = RandomOptions(rng, colour);
            const int maxv = type == PixelType::kU8 ? 255 : 65535;
            const int noise = static_cast<int>(rng() % 3) * (maxv / 40);
            auto img = MakeImage(sz[0], sz[1], channels, type, layout,
                                 test::BlobsAndNoise(static_cast<std::uint32_t>(rng()), sz[0], sz[1], maxv, noise));
            ExpectMatchesReference(img.view, o);
            if (HasFatalFailure()) return;
            ++cases;
          }
  EXPECT_EQ(cases, 9 * 2 * 3 * 3 * 2);
}

TEST(SegmenterVsReference, PureNoiseEveryOption) {
  // Uniform noise stresses merges, recycled labels and long adjacency lists.
  std::mt19937 rng(777);
  for (int smoothing = 0; smoothing <= 2; ++smoothing)
    for (const int conn : {4, 8})
      for (const bool colour : {false, true}) {
        SegmenterOptions o;
        o.colour = colour;
        o.smoothing = smoothing;
        o.connectivity = conn;
        o.run_threshold = 20 + static_cast<int>(rng() % 30);
        o.step_threshold = 30 + static_cast<int>(rng() % 60);
        o.link_threshold = 10 + static_cast<int>(rng() % 40);
        o.edge_samples = 2;
        o.keep_spans = true;
        const std::uint32_t seed = static_cast<std::uint32_t>(rng());
        auto img = MakeImage(53, 41, 3, PixelType::kU8, Layout::kPadded,
                             [&](int x, int y, int c) { return static_cast<int>(test::Hash(seed, x, y, c) % 256); });
        ExpectMatchesReference(img.view, o);
        if (HasFatalFailure()) return;
      }
}

TEST(SegmenterVsReference, StructuredPictures) {
  std::mt19937 rng(99);
  for (const Named& p : StructuredPictures())
    for (const int conn : {4, 8})
      for (int smoothing = 0; smoothing <= 2; ++smoothing)
        for (const bool colour : {false, true}) {
          SegmenterOptions o;
          o.colour = colour;
          o.smoothing = smoothing;
          o.connectivity = conn;
          o.run_threshold = 4 + static_cast<int>(rng() % 20);
          o.step_threshold = 8 + static_cast<int>(rng() % 40);
          o.link_threshold = 3 + static_cast<int>(rng() % 20);
          o.edge_samples = 2 + static_cast<int>(rng() % 3);
          o.keep_spans = true;
          auto img = MakeImage(p.w, p.h, 3, PixelType::kU8, Layout::kContiguous, p.f);
          SCOPED_TRACE(p.name);
          ExpectMatchesReference(img.view, o);
          if (HasFatalFailure()) return;
        }
}

TEST(SegmenterVsReference, FastBlockPathAtItsLimits) {
  // Wide rows of values that spread by T_run, T_run + 1 or T_run + 2 around
  // a slowly moving base: blocks of 8 right at the limits of the fast path's
  // sufficient condition (hi - lo <= T_run, mean within [hi - T, lo + T]),
  // for the SIMD (uint8) and scalar (uint16) block code, grey and colour.
  std::mt19937 rng(4242);
  const int kWidthMax = 64 + 199, kHeight = 3;  // x / 37 * 3 + y + spread <= 31
  for (int rep = 0; rep < 24; ++rep) {
    SegmenterOptions o;
    o.smoothing = 0;
    o.colour = rep % 3 != 1;
    o.run_threshold = 1 + static_cast<int>(rng() % 6);
    o.step_threshold = 255;
    o.link_threshold = static_cast<int>(rng() % 4);
    o.absorb_transitions = rep % 2 == 0;
    o.keep_spans = true;
    const int spread = o.run_threshold + static_cast<int>(rng() % 3);
    const PixelType type = rep % 4 < 2 ? PixelType::kU8 : PixelType::kU16;
    const int scale = type == PixelType::kU8 ? 1 : 257;
    const std::uint32_t seed = static_cast<std::uint32_t>(rng());
    const int w = 64 + static_cast<int>(rng() % 200), h = kHeight;
    static_assert((kWidthMax - 1) / 37 * 3 + kHeight - 1 + 8 + 224 <= 255, "values stay in 8 bits");
    auto img = MakeImage(w, h, 3, type, Layout::kContiguous, [&](int x, int y, int c) {
      // Mid-range, at the bottom and at the top of the range (up to 255 x scale).
      const int base = (rep < 8 ? 100 : rep < 16 ? 0 : 224) + (x / 37) * 3 + y;
      return (base + static_cast<int>(test::Hash(seed, x, y, c) % static_cast<unsigned>(spread + 1))) * scale;
    });
    ExpectMatchesReference(img.view, o);
    if (HasFatalFailure()) return;
    o.second_moments = false;  // 8-bit colour then decides 8 textured pixels at once
    ExpectMatchesReference(img.view, o);
    if (HasFatalFailure()) return;
  }
}

TEST(SegmenterVsReference, TallNarrowAndWideFlat) {
  // Segments taller than 2K rows exercise the stride doubling and decimation
  // (also across merges); wide rows exercise long run tables.
  SegmenterOptions o;
  o.edge_samples = 2;
  o.smoothing = 1;
  o.keep_spans = true;
  auto tall = MakeImage(3, 300, 1, PixelType::kU8, Layout::kContiguous,
                        [](int x, int y, int) { return x == 1 && y % 97 == 50 ? 250 : 10 + (y / 60) * 3; });
  ExpectMatchesReference(tall.view, o);
  auto zig = MakeImage(9, 200, 1, PixelType::kU8, Layout::kFlipped, [](int x, int y, int) {
    // Two columns that join every 37 rows: merges of segments with different strides.
    return (x == 2 || x == 6 || (y % 37 == 36)) ? 200 : 20;
  });
  o.smoothing = 0;
  o.connectivity = 8;
  ExpectMatchesReference(zig.view, o);
  auto wide = MakeImage(700, 3, 3, PixelType::kU16, Layout::kPadded,
                        test::BlobsAndNoise(4, 700, 3, 65535, 2000));
  o.colour = true;
  ExpectMatchesReference(wide.view, o);
}

// ---------------------------------------------------------------- real data

std::optional<cv::Mat> ReadRgb(const std::string& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) return std::nullopt;
  if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
  return m;
}

ImageView ViewOf(const cv::Mat& m) {
  return ImageView(m.data, m.cols, m.rows, m.channels(), m.depth() == CV_16U ? PixelType::kU16 : PixelType::kU8,
                   static_cast<std::ptrdiff_t>(m.step));
}

TEST(SegmenterVsReference, RealImages) {
  const std::string root = test::DataRoot();
  const std::vector<std::string> files = {"middlebury2014_Q/Adirondack/im0.png", "middlebury2014_Q/Teddy/im1.png",
                                          "kitti2012/000027_10/image_0.png"};
  int found = 0;
  for (const std::string& f : files) {
    auto m = ReadRgb(root + "/" + f);
    if (!m) continue;
    ++found;
    for (const bool colour : {false, true}) {
      if (colour && m->channels() == 1) continue;
      SegmenterOptions o;
      o.colour = colour;
      o.connectivity = colour ? 8 : 4;
      o.keep_spans = colour;
      SCOPED_TRACE(f);
      ExpectMatchesReference(ViewOf(*m), o);
      if (HasFatalFailure()) return;
      const Segmentation s = SegmentImage(ViewOf(*m), o, true);
      ExpectConsistent(ViewOf(*m), o, s);
      if (HasFatalFailure()) return;
    }
  }
  if (found == 0) GTEST_SKIP() << "no stereo data under SEGSTEREO_DATA='" << root << "'";
}

// ---------------------------------------------------------------- properties

TEST(SegmenterProperties, ConsistentWithItsLabelImage) {
  std::mt19937 rng(2024);
  for (int rep = 0; rep < 40; ++rep) {
    const int w = 1 + static_cast<int>(rng() % 60), h = 1 + static_cast<int>(rng() % 50);
    const bool colour = rng() % 2 == 0;
    SegmenterOptions o = RandomOptions(rng, colour);
    auto img = MakeImage(w, h, 3, rng() % 2 ? PixelType::kU8 : PixelType::kU16, Layout::kPadded,
                         test::BlobsAndNoise(static_cast<std::uint32_t>(rng()), w, h, 255, 10));
    const Segmentation s = SegmentImage(img.view, o, true);
    ExpectConsistent(img.view, o, s);
    if (HasFatalFailure()) return;
  }
  for (const Named& p : StructuredPictures())
    for (const int conn : {4, 8}) {
      SegmenterOptions o;
      o.connectivity = conn;
      o.colour = true;
      auto img = MakeImage(p.w, p.h, 3, PixelType::kU8, Layout::kContiguous, p.f);
      SCOPED_TRACE(p.name);
      ExpectConsistent(img.view, o, SegmentImage(img.view, o, true));
      if (HasFatalFailure()) return;
    }
}

TEST(SegmenterProperties, RowByRowEqualsWhole) {
  std::mt19937 rng(31);
  for (int rep = 0; rep < 20; ++rep) {
    const int w = 1 + static_cast<int>(rng() % 70), h = 1 + static_cast<int>(rng() % 40);
    SegmenterOptions o = RandomOptions(rng, rng() % 2 == 0);
    auto img = MakeImage(w, h, 4, PixelType::kU8, Layout::kFlipped,
                         test::BlobsAndNoise(static_cast<std::uint32_t>(rng()), w, h, 255, 12));
    const std::string what = Describe(img.view, o);
    const auto whole = Stream(img.view, o, Feed::kWhole);
    ExpectSameSegments(Stream(img.view, o, Feed::kRowPointers), whole, what + " row pointers");
    ExpectSameSegments(Stream(img.view, o, Feed::kChunks, nullptr, static_cast<std::uint32_t>(rep)), whole,
                       what + " chunks");
    ExpectSameSegments(SegmentImage(img.view, o).segments, whole, what + " SegmentImage");
    ExpectSameSegments(Stream(img.view, o, Feed::kReadingCallback, nullptr, static_cast<std::uint32_t>(rep)), whole,
                       what + " reading callback");
    ExpectSameSegments(Stream(img.view, o, Feed::kPartlyMovingCallback, nullptr, static_cast<std::uint32_t>(rep)),
                       whole, what + " partly moving callback");
    if (HasFatalFailure()) return;
  }
}

TEST(SegmenterProperties, EmittedAsSoonAsClosed) {
  // A segment whose last row is y1 is closed when work row y1 + 1 is
  // complete, i.e. while input row y1 + 1 + delay is pushed (or in Finish()).
  std::mt19937 rng(8);
  for (int rep = 0; rep < 24; ++rep) {
    const int w = 5 + static_cast<int>(rng() % 40), h = 2 + static_cast<int>(rng() % 40);
    SegmenterOptions o = RandomOptions(rng, rep % 2 == 0);
    o.smoothing = rep % 3;
    auto img = MakeImage(w, h, 3, PixelType::kU8, Layout::kContiguous,
                         test::BlobsAndNoise(static_cast<std::uint32_t>(rng()), w, h, 255, 8));
    LineSegmenter seg(w, 3, PixelType::kU8, o, h);
    std::vector<std::pair<int, int>> arrivals;  // (y1, rows pushed; -1 = in Finish)
    bool in_finish = false;
    seg.SetCallback([&](Segment&& s) { arrivals.push_back({s.y1, in_finish ? -1 : seg.rows_pushed()}); });
    for (int y = 0; y < h; ++y) seg.PushRow(img.view.row<std::uint8_t>(y));
    in_finish = true;
    seg.Finish();
    ASSERT_FALSE(arrivals.empty());
    for (const auto& [y1, pushed] : arrivals) {
      const int closes_at = y1 + 2 + o.smoothing;  // rows pushed when work row y1+1 is produced
      if (closes_at <= h) EXPECT_EQ(pushed, closes_at) << "y1 " << y1 << " smoothing " << o.smoothing;
      else EXPECT_EQ(pushed, -1) << "y1 " << y1 << " smoothing " << o.smoothing;
    }
  }
}

TEST(SegmenterProperties, MemoryIsBoundedByTheWidth) {
  // Streaming rows generated on the fly: the label table never exceeds 2 * width
  // and the state does not grow with the height.
  const int w = 96;
  SegmenterOptions o;
  o.smoothing = 1;
  std::vector<std::uint8_t> row(static_cast<std::size_t>(w));
  std::size_t bytes_short = 0;
  for (const int h : {500, 5000}) {
    LineSegmenter seg(w, 1, PixelType::kU8, o);
    std::int64_t count = 0;
    seg.SetCallback([&count](Segment&&) { ++count; });
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x)
        row[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(test::Hash(static_cast<std::uint32_t>(y % 500), x, 0, 0) % 256);
      seg.PushRow(row.data());
    }
    seg.Finish();
    const SegmenterStats& st = seg.stats();
    EXPECT_LE(st.peak_live_segments, 2 * w);
    EXPECT_EQ(st.label_table_size, st.peak_live_segments);  // recycled: the table is the peak
    EXPECT_LE(st.peak_runs_per_row, w);
    EXPECT_EQ(st.segments, count);
    EXPECT_GT(count, h);  // noise: many segments, far more than the table holds
    if (h == 500) bytes_short = st.state_bytes;
    else EXPECT_LE(st.state_bytes, bytes_short * 3 / 2) << "state grew with the height";
  }
}

TEST(SegmenterProperties, PeakLiveLabelsOnWorstCaseNoise) {
  // Single-pixel runs everywhere (T = 0 on noise): every pixel a segment, and
  // under 8-connectivity every run overlaps three runs above (the most
  // overlaps a row can have).
  const int w = 41, h = 30;
  for (const int conn : {4, 8}) {
    SegmenterOptions o = Plain();
    o.run_threshold = o.step_threshold = o.link_threshold = 0;
    o.connectivity = conn;
    auto img = MakeImage(w, h, 1, PixelType::kU8, Layout::kContiguous, [](int x, int y, int) {
      return (x + y) % 2 ? 255 : static_cast<int>(test::Hash(1, x, y, 0) % 250);
    });
    SegmenterStats st;
    const auto segs = Stream(img.view, o, Feed::kWhole, &st);
    EXPECT_GT(static_cast<int>(segs.size()), w * h / 3);  // diagonal links join some under 8-connectivity
    EXPECT_LE(st.peak_live_segments, 2 * w);
    EXPECT_GE(st.peak_live_segments, w);
    ExpectMatchesReference(img.view, o);
  }
}

TEST(SegmenterProperties, ReusableAfterFinishAndAfterReset) {
  SegmenterOptions o;
  o.colour = true;
  o.keep_spans = true;
  auto a = MakeImage(30, 20, 3, PixelType::kU8, Layout::kContiguous, test::BlobsAndNoise(1, 30, 20, 255, 9));
  auto b = MakeImage(30, 20, 3, PixelType::kU8, Layout::kContiguous, test::BlobsAndNoise(2, 30, 20, 255, 9));
  const auto ref_a = Stream(a.view, o, Feed::kWhole);
  const auto ref_b = Stream(b.view, o, Feed::kWhole);
  LineSegmenter seg(30, 3, PixelType::kU8, o);
  seg.PushRows(a.view);
  seg.Finish();
  ExpectSameSegments(seg.TakeSegments(), ref_a, "first frame");
  EXPECT_THROW(seg.PushRows(b.view), InvalidArgument);  // finished: needs Reset()
  seg.Reset();
  seg.PushRows(b.view);
  seg.Finish();
  ExpectSameSegments(seg.TakeSegments(), ref_b, "second frame");
  // Reset in the middle of a frame drops it.
  seg.Reset();
  seg.PushRows(a.view.rows(0, 7));
  seg.Reset();
  EXPECT_TRUE(seg.TakeSegments().empty());  // Reset discards what the dropped frame emitted
  seg.PushRows(b.view);
  seg.Finish();
  ExpectSameSegments(seg.TakeSegments(), ref_b, "after a dropped frame");
  EXPECT_EQ(seg.stats().rows, 20);
}

TEST(SegmenterProperties, NegativeStrideEqualsFlippedCopy) {
  auto flipped = MakeImage(23, 19, 3, PixelType::kU16, Layout::kFlipped, test::BlobsAndNoise(6, 23, 19, 65535, 900));
  auto plain = MakeImage(23, 19, 3, PixelType::kU16, Layout::kContiguous, test::BlobsAndNoise(6, 23, 19, 65535, 900));
  SegmenterOptions o;
  o.colour = true;
  o.keep_spans = true;
  ExpectSameSegments(SegmentImage(flipped.view, o).segments, SegmentImage(plain.view, o).segments, "flipped");
}

TEST(SegmenterProperties, NeighboursOffChangesOnlyTheLists) {
  auto img = MakeImage(45, 33, 3, PixelType::kU8, Layout::kPadded, test::BlobsAndNoise(17, 45, 33, 255, 10));
  SegmenterOptions on;
  on.keep_spans = true;
  SegmenterOptions off = on;
  off.neighbours = false;
  auto a = SegmentImage(img.view, on).segments;
  const auto b = SegmentImage(img.view, off).segments;
  std::size_t listed = 0;
  for (Segment& s : a) {
    listed += s.earlier_neighbours.size();
    s.earlier_neighbours.clear();
  }
  EXPECT_GT(listed, a.size());  // the lists were not empty with neighbours on
  ExpectSameSegments(a, b, "neighbours off");
}

TEST(SegmenterProperties, NoSecondMomentsChangesOnlySumSq) {
  // second_moments = false: every sum_sq 0, everything else as with them, on
  // random images, types and options, grey and colour, through the block path
  // (flat blobs) and the per-pixel path (noise).
  std::mt19937 rng(77);
  std::int64_t squares = 0;
  for (int rep = 0; rep < 40; ++rep) {
    const int w = 1 + static_cast<int>(rng() % 90), h = 1 + static_cast<int>(rng() % 50);
    SegmenterOptions with = RandomOptions(rng, rng() % 2 == 0);
    with.second_moments = true;
    SegmenterOptions without = with;
    without.second_moments = false;
    auto img = MakeImage(w, h, 3, rng() % 2 ? PixelType::kU8 : PixelType::kU16, Layout::kPadded,
                         test::BlobsAndNoise(static_cast<std::uint32_t>(rng()), w, h, rng() % 2 ? 255 : 65535,
                                             static_cast<int>(rng() % 20)));
    const std::string what = Describe(img.view, without);
    auto a = SegmentImage(img.view, with).segments;
    const auto b = SegmentImage(img.view, without).segments;
    for (const Segment& s : b)
      for (std::int64_t q : s.sum_sq) ASSERT_EQ(q, 0) << what;
    for (Segment& s : a) {
      for (std::int64_t q : s.sum_sq) squares += q != 0;
      s.sum_sq.fill(0);
    }
    ExpectSameSegments(a, b, what);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(squares, 500);  // the comparison had squares to drop
}

TEST(SegmenterProperties, NoEdgeSamplesChangesOnlyTheSamples) {
  // edge_samples = 0: no samples (stride 0), everything else as with samples,
  // on random images and options (also the reference and the properties).
  std::mt19937 rng(2024);
  int sampled = 0;
  for (int rep = 0; rep < 40; ++rep) {
    const int w = 1 + static_cast<int>(rng() % 60), h = 1 + static_cast<int>(rng() % 70);
    SegmenterOptions with = RandomOptions(rng, rng() % 2 == 0);
    with.keep_spans = true;
    SegmenterOptions without = with;
    without.edge_samples = 0;
    auto img = MakeImage(w, h, 3, rng() % 2 ? PixelType::kU8 : PixelType::kU16, Layout::kPadded,
                         test::BlobsAndNoise(static_cast<std::uint32_t>(rng()), w, h, rng() % 2 ? 255 : 65535, 9));
    const std::string what = Describe(img.view, without);
    ExpectMatchesReference(img.view, without);
    if (HasFatalFailure()) return;
    const Segmentation none = SegmentImage(img.view, without, true);
    ExpectConsistent(img.view, without, none);
    if (HasFatalFailure()) return;
    ExpectSameSegments(Stream(img.view, without, Feed::kRowPointers), none.segments, what + " row pointers");
    auto a = SegmentImage(img.view, with).segments;
    for (Segment& s : a) {
      sampled += static_cast<int>(s.edges.size());
      s.edges.clear();
      s.sample_stride = 0;
    }
    ExpectSameSegments(a, none.segments, what + " against samples");
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(sampled, 1000);  // the comparison had samples to drop
  // Tall segments (stride growth, merges of strided segments) without samples.
  SegmenterOptions o;
  o.edge_samples = 0;
  o.smoothing = 0;
  o.connectivity = 8;
  o.keep_spans = true;
  auto zig = MakeImage(9, 200, 1, PixelType::kU8, Layout::kFlipped,
                       [](int x, int y, int) { return (x == 2 || x == 6 || (y % 37 == 36)) ? 200 : 20; });
  ExpectMatchesReference(zig.view, o);
  for (const Named& p : StructuredPictures()) {
    o.colour = true;
    auto img = MakeImage(p.w, p.h, 3, PixelType::kU8, Layout::kContiguous, p.f);
    SCOPED_TRACE(p.name);
    ExpectMatchesReference(img.view, o);
    if (HasFatalFailure()) return;
  }
}

TEST(SegmenterProperties, PaintLabelsNeedsSpans) {
  auto img = MakeImage(8, 6, 1, PixelType::kU8, Layout::kContiguous, test::BlobsAndNoise(3, 8, 6, 255, 0));
  SegmenterOptions o;
  const auto s = SegmentImage(img.view, o);
  EXPECT_THROW(PaintLabels(s.segments, 8, 6), InvalidArgument);
  o.keep_spans = true;
  const auto t = SegmentImage(img.view, o, true);
  EXPECT_TRUE(PaintLabels(t.segments, 8, 6) == t.labels);
  EXPECT_THROW(PaintLabels(t.segments, 4, 6), InvalidArgument);
  EXPECT_THROW(PaintLabels(t.segments, 0, 6), InvalidArgument);
}

// ---------------------------------------------------------------- errors

TEST(SegmenterErrors, OptionsCheckNamesTheField) {
  const auto expect_bad = [](const SegmenterOptions& o, const char* field) {
    try {
      o.Check();
      ADD_FAILURE() << field << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SegmenterOptions o;
  EXPECT_NO_THROW(o.Check());
  { auto b = o; b.smoothing = 3; expect_bad(b, "smoothing"); }
  { auto b = o; b.smoothing = -1; expect_bad(b, "smoothing"); }
  { auto b = o; b.run_threshold = -1; expect_bad(b, "run_threshold"); }
  { auto b = o; b.run_threshold = 256; expect_bad(b, "run_threshold"); }
  { auto b = o; b.step_threshold = 300; expect_bad(b, "step_threshold"); }
  { auto b = o; b.link_threshold = -5; expect_bad(b, "link_threshold"); }
  { auto b = o; b.connectivity = 6; expect_bad(b, "connectivity"); }
  { auto b = o; b.edge_samples = 1; expect_bad(b, "edge_samples"); }
  { auto b = o; b.edge_samples = -1; expect_bad(b, "edge_samples"); }
  { auto b = o; b.edge_samples = (1 << 20) + 1; expect_bad(b, "edge_samples"); }
  { auto b = o; b.edge_samples = 0; EXPECT_NO_THROW(b.Check()); }  // no samples
  { auto b = o; b.edge_samples = 2; EXPECT_NO_THROW(b.Check()); }
  { auto b = o; b.min_segment_area = -1; expect_bad(b, "min_segment_area"); }
  { auto b = o; b.input_max = 70000; expect_bad(b, "input_max"); }
  { auto b = o; b.input_max = -1; expect_bad(b, "input_max"); }
}

TEST(SegmenterErrors, BadConstructionAndRows) {
  SegmenterOptions o;
  EXPECT_THROW(LineSegmenter(0, 1, PixelType::kU8, o), InvalidArgument);
  EXPECT_THROW(LineSegmenter((1 << 23) + 1, 1, PixelType::kU8, o), InvalidArgument);
  EXPECT_THROW(LineSegmenter(4, 2, PixelType::kU8, o), TypeMismatch);
  EXPECT_THROW(LineSegmenter(4, 1, PixelType::kF32, o), TypeMismatch);
  EXPECT_THROW(LineSegmenter(4, 1, PixelType::kU8, o, -1), InvalidArgument);
  SegmenterOptions bad = o;
  bad.connectivity = 5;
  EXPECT_THROW(LineSegmenter(4, 1, PixelType::kU8, bad), InvalidArgument);

  LineSegmenter seg(4, 3, PixelType::kU8, o, 2);
  const std::uint16_t row16[12] = {};
  const std::uint8_t row8[12] = {};
  EXPECT_THROW(seg.PushRow(row16), TypeMismatch);
  EXPECT_THROW(seg.PushRow(static_cast<const std::uint8_t*>(nullptr)), InvalidArgument);
  EXPECT_THROW(seg.Finish(), InvalidArgument);  // no rows
  auto narrow = MakeImage(3, 1, 3, PixelType::kU8, Layout::kContiguous, [](int, int, int) { return 1; });
  EXPECT_THROW(seg.PushRows(narrow.view), InvalidArgument);  // row length
  auto grey = MakeImage(4, 1, 1, PixelType::kU8, Layout::kContiguous, [](int, int, int) { return 1; });
  EXPECT_THROW(seg.PushRows(grey.view), TypeMismatch);  // channel count
  auto deep = MakeImage(4, 1, 3, PixelType::kU16, Layout::kContiguous, [](int, int, int) { return 1; });
  EXPECT_THROW(seg.PushRows(deep.view), TypeMismatch);  // pixel type
  EXPECT_THROW(seg.PushRows(ImageView()), InvalidArgument);  // empty
  seg.PushRow(row8);
  EXPECT_THROW(seg.Finish(), InvalidArgument);  // 1 of 2 declared rows
  seg.PushRow(row8);
  EXPECT_THROW(seg.PushRow(row8), InvalidArgument);  // more than declared
  seg.Finish();
  EXPECT_THROW(seg.PushRow(row8), InvalidArgument);  // after Finish
  EXPECT_THROW(seg.Finish(), InvalidArgument);        // twice
  EXPECT_EQ(seg.TakeSegments().size(), 1u);  // a flat frame is one segment
  seg.Reset();
  seg.PushRow(row8);
  seg.PushRow(row8);
  EXPECT_NO_THROW(seg.Finish());
  EXPECT_EQ(seg.TakeSegments().size(), 1u);
}

TEST(SegmenterErrors, BadWholeImages) {
  SegmenterOptions o;
  EXPECT_THROW(SegmentImage(ImageView(), o), InvalidArgument);
  std::vector<float> f(16);
  EXPECT_THROW(SegmentImage(ImageView(f.data(), 4, 4, 1, PixelType::kF32, 16), o), TypeMismatch);
  std::vector<std::uint8_t> two(32);
  EXPECT_THROW(SegmentImage(ImageView(two.data(), 4, 4, 2, PixelType::kU8, 8), o), TypeMismatch);
  o.smoothing = 7;
  std::vector<std::uint8_t> g(16);
  EXPECT_THROW(SegmentImage(ImageView(g.data(), 4, 4, 1, PixelType::kU8, 4), o), InvalidArgument);
  EXPECT_THROW(SegmentImageReference(ImageView(g.data(), 4, 4, 1, PixelType::kU8, 4), o), InvalidArgument);
}

}  // namespace
}  // namespace segstereo
