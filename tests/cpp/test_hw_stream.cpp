// The hardware model's segment stream equals LineSegmenter's for the same
// options: ids, row ranges, bounding boxes, areas, integer sums, run counts,
// the small flag and the emission order; and the label-table occupancy
// equals the software's (the same allocation order).
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "hw_test_util.hpp"
#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/line_filter_stage.hpp"
#include "segstereo/hdl/pixel_source.hpp"
#include "segstereo/io.hpp"
#include "segstereo/line_filter.hpp"
#include "segstereo/segmenter.hpp"
#include "segstereo/synth.hpp"
#include "test_support.hpp"

namespace segstereo {
namespace {

using hwtest::ExpectSameStream;
using hwtest::KeepOptions;
using hwtest::MakeU8;
using hwtest::Noise;
using hwtest::SoftwareStream;

// Simulates a pair whose views are `left` and a shifted copy (both views
// run through the model; the right view is checked too).
void CheckBothViews(const ImageView& left, const ImageView& right, const hdl::HwOptions& o, const std::string& what) {
  const hdl::HwReport r = hdl::Simulate(left, right, o);
  ExpectSameStream(r.left_segments, SoftwareStream(left, o), what + " (left)");
  ExpectSameStream(r.right_segments, SoftwareStream(right, o), what + " (right)");
  SegmenterOptions so = o.segmenter;
  so.min_segment_area = hdl::MatcherMinArea(o, left.width, left.height);
  const Segmentation sw = SegmentImage(left, so);
  EXPECT_EQ(r.left.runs, sw.stats.runs) << what;
  EXPECT_EQ(r.left.merges, sw.stats.merges) << what;
  EXPECT_EQ(r.left.peak_live_labels, sw.stats.peak_live_segments) << what;
  EXPECT_EQ(r.left.label_slots_used, sw.stats.label_table_size) << what;
  EXPECT_EQ(r.left.peak_runs_per_row, sw.stats.peak_runs_per_row) << what;
}

TEST(HwStream, RandomImagesEveryOptionAndPpc) {
  std::mt19937 rng(5);
  const int sizes[][2] = {{1, 1}, {1, 7}, {9, 1}, {13, 5}, {31, 9}, {64, 3}, {37, 23}};
  int cases = 0;
  for (const auto& sz : sizes) {
    for (int trial = 0; trial < 6; ++trial) {
      const int w = sz[0], h = sz[1];
      const int ch = (trial % 3 == 0) ? 1 : 3;
      // Piecewise-flat noise so that runs, links and merges all happen.
      const int block = 1 + trial % 4;
      std::uniform_int_distribution<int> level(0, 5), jitter(-6, 6);
      std::vector<int> levels(static_cast<std::size_t>((w / block + 2) * (h / block + 2) * 3));
      for (int& v : levels) v = level(rng) * 40;
      const Image<std::uint8_t> a = MakeU8(w, h, ch, [&](int x, int y, int c) {
        return levels[static_cast<std::size_t>(((y / block) * (w / block + 2) + x / block) * 3 + c)] + jitter(rng);
      });
      const Image<std::uint8_t> b = Noise(w, h, ch, static_cast<unsigned>(trial + 1));
      hdl::HwOptions o = KeepOptions();
      o.ppc = 1 << (trial % 4);
      o.segmenter.colour = trial % 2 == 0;
      o.segmenter.smoothing = trial % 3;
      o.segmenter.connectivity = trial % 4 == 1 ? 8 : 4;
      o.segmenter.absorb_transitions = trial != 4;
      o.segmenter.run_threshold = 6 + 4 * (trial % 3);
      o.segmenter.link_threshold = 2 + trial;
      o.overlap_end_of_row = trial % 2 == 1;
      o.run_fifo_depth = 1 + trial;  // shallow FIFOs: stalls must not change the stream
      o.segment_fifo_depth = 1;
      CheckBothViews(a.view(), b.view(), o,
                     std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(ch) + " trial " +
                         std::to_string(trial));
      ++cases;
    }
  }
  EXPECT_EQ(cases, 42);
}

TEST(HwStream, Uint16AndInputMax) {
  Image<std::uint16_t> a(29, 11, 3), b(29, 11, 3);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> d(0, 4095);
  for (int y = 0; y < 11; ++y)
    for (int x = 0; x < 29; ++x)
      for (int c = 0; c < 3; ++c) {
        a.at(x, y, c) = static_cast<std::uint16_t>(((x / 5 + y / 3) % 3) * 1300 + d(rng) % 40);
        b.at(x, y, c) = static_cast<std::uint16_t>(d(rng));
      }
  for (const int input_max : {0, 4095}) {
    hdl::HwOptions o = KeepOptions();
    o.ppc = 2;
    o.segmenter.input_max = input_max;
    CheckBothViews(a.view(), b.view(), o, "uint16 input_max " + std::to_string(input_max));
  }
}

TEST(HwStream, StructuredPictures) {
  const int w = 48, h = 30;
  const std::vector<std::pair<std::string, std::function<int(int, int, int)>>> pics = {
      {"stripes", [](int x, int, int) { return (x / 4) % 2 ? 200 : 10; }},
      {"checker", [](int x, int y, int) { return ((x / 5) + (y / 3)) % 2 ? 180 : 30; }},
      {"rings", [](int x, int y, int) { return ((std::abs(x - 24) + std::abs(y - 15)) / 4) % 2 ? 220 : 20; }},
      {"U shapes", [](int x, int y, int) { return (y > 25 || x % 12 < 2) ? 200 : 40; }},
      {"gradient", [](int x, int y, int c) { return x * 5 + y + c * 7; }},
      {"comb", [](int x, int y, int) { return (y < 20 && x % 3 == 0) ? 250 : 0; }},
      {"blur edges", [](int x, int, int) { return x < 20 ? 20 : (x > 22 ? 220 : 20 + (x - 19) * 50); }},
  };
  for (const auto& [name, f] : pics) {
    const Image<std::uint8_t> img = MakeU8(w, h, 3, f);
    for (const int ppc : {1, 4, 8}) {
      hdl::HwOptions o = KeepOptions();
      o.ppc = ppc;
      o.segmenter.connectivity = ppc == 4 ? 8 : 4;
      CheckBothViews(img.view(), img.view(), o, name + " ppc " + std::to_string(ppc));
    }
  }
}

TEST(HwStream, SyntheticScene) {
  SynthOptions so;
  so.width = 160;
  so.height = 96;
  so.seed = 11;
  const SynthScene s = RenderSynthScene(so);
  hdl::HwOptions o = KeepOptions();
  o.ppc = 2;
  CheckBothViews(s.left.view(), s.right.view(), o, "synthetic 160x96");
}

TEST(HwStream, RealPairs) {
  const char* pairs[][2] = {{"middlebury2014_Q/Adirondack/im0.png", "middlebury2014_Q/Adirondack/im1.png"},
                            {"middlebury2014_Q/Teddy/im0.png", "middlebury2014_Q/Teddy/im1.png"},
                            {"kitti2012/000027_10/image_0.png", "kitti2012/000027_10/image_1.png"}};
  int done = 0;
  for (const auto& p : pairs) {
    const std::string lp = testing::DataFile(p[0]), rp = testing::DataFile(p[1]);
    if (lp.empty() || rp.empty()) continue;
    const LoadedImage l = ReadImage(lp), r = ReadImage(rp);
    const ImageView lv = l.type == PixelType::kU8 ? l.u8.view() : l.u16.view();
    const ImageView rv = r.type == PixelType::kU8 ? r.u8.view() : r.u16.view();
    hdl::HwOptions o = KeepOptions();
    o.ppc = done == 1 ? 8 : 4;  // 718, 450 and 1242 wide: partial last beats
    CheckBothViews(lv, rv, o, p[0]);
    ++done;
  }
  if (done == 0) GTEST_SKIP() << "no stereo data (SEGSTEREO_DATA)";
}

// The filter stage's work beats equal LineFilter's rows (every smoothing,
// colour or grey, every ppc, awkward sizes).
TEST(HwStream, FilterStageEqualsLineFilter) {
  for (const auto& sz : std::vector<std::pair<int, int>>{{1, 1}, {3, 2}, {11, 4}, {17, 9}}) {
    for (int ch : {1, 3})
      for (int smoothing = 0; smoothing <= 2; ++smoothing)
        for (int ppc : {1, 2, 4, 8})
          for (bool colour : {false, true}) {
            const Image<std::uint8_t> img = Noise(sz.first, sz.second, ch, static_cast<unsigned>(ppc * 7 + smoothing));
            LineFilter ref(sz.first, ch, PixelType::kU8, colour, smoothing);
            std::vector<std::vector<std::uint16_t>> want;
            auto take = [&] {
              want.emplace_back(ref.Row(), ref.Row() + static_cast<std::size_t>(sz.first) * ref.channels());
            };
            for (int y = 0; y < sz.second; ++y)
              if (ref.Push(img.row(y))) take();
            while (ref.Flush()) take();
            hdl::PixelSource src(img.view(), ppc, (sz.first + ppc - 1) / ppc);
            hdl::LineFilterStage f(sz.first, sz.second, ch, colour, smoothing, ppc);
            hdl::Channel<hdl::PixelBeat> in("in", 1), out("out", 1);
            std::vector<std::vector<std::uint16_t>> got(static_cast<std::size_t>(sz.second));
            for (std::int64_t t = 0; t < 10000 && !f.done(); ++t) {
              while (out.CanPop()) {
                const hdl::PixelBeat b = out.Pop();
                auto& row = got[static_cast<std::size_t>(b.y)];
                row.insert(row.end(), b.v.begin(), b.v.begin() + b.count * f.work_channels());
              }
              f.Tick(t, in, out);
              src.Tick(t, in);
            }
            while (out.CanPop()) {
              const hdl::PixelBeat b = out.Pop();
              auto& row = got[static_cast<std::size_t>(b.y)];
              row.insert(row.end(), b.v.begin(), b.v.begin() + b.count * f.work_channels());
            }
            ASSERT_EQ(got, want) << sz.first << "x" << sz.second << "x" << ch << " smoothing " << smoothing
                                 << " ppc " << ppc << " colour " << colour;
          }
  }
}

}  // namespace
}  // namespace segstereo
