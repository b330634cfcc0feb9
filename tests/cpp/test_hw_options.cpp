// Bad configurations give clear errors naming the field; presets.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "hw_test_util.hpp"
#include "segstereo/errors.hpp"
#include "segstereo/hdl/analytic.hpp"
#include "segstereo/hdl/presets.hpp"

namespace segstereo {
namespace {

void ExpectInvalid(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(HwOptions, EveryBadFieldIsNamed) {
  const std::vector<std::pair<std::function<void(hdl::HwOptions&)>, std::string>> bad = {
      {[](hdl::HwOptions& o) { o.clock_hz = 0; }, "clock_hz"},
      {[](hdl::HwOptions& o) { o.clock_hz = -5; }, "clock_hz"},
      {[](hdl::HwOptions& o) { o.ppc = 3; }, "ppc"},
      {[](hdl::HwOptions& o) { o.ppc = 16; }, "ppc"},
      {[](hdl::HwOptions& o) { o.hblank = -1; }, "hblank"},
      {[](hdl::HwOptions& o) { o.vblank = -1; }, "vblank"},
      {[](hdl::HwOptions& o) { o.sensor_fps = -1; }, "sensor_fps"},
      {[](hdl::HwOptions& o) { o.input_fifo_depth = 0; }, "input_fifo_depth"},
      {[](hdl::HwOptions& o) { o.beat_fifo_depth = 0; }, "beat_fifo_depth"},
      {[](hdl::HwOptions& o) { o.raw_run_fifo_depth = 0; }, "raw_run_fifo_depth"},
      {[](hdl::HwOptions& o) { o.run_fifo_depth = 0; }, "run_fifo_depth"},
      {[](hdl::HwOptions& o) { o.segment_fifo_depth = 0; }, "segment_fifo_depth"},
      {[](hdl::HwOptions& o) { o.dp_row_queue_depth = 0; }, "dp_row_queue_depth"},
      {[](hdl::HwOptions& o) { o.merge_cycles = -1; }, "merge_cycles"},
      {[](hdl::HwOptions& o) { o.label_slots = -1; }, "label_slots"},
      {[](hdl::HwOptions& o) { o.axi_bits = 8; }, "axi_bits"},
      {[](hdl::HwOptions& o) { o.sampled_rows = 0; }, "sampled_rows"},
      {[](hdl::HwOptions& o) { o.candidates = 0; }, "candidates"},
      {[](hdl::HwOptions& o) { o.min_run_fraction = 0.5; }, "min_run_fraction"},
      {[](hdl::HwOptions& o) { o.max_disparity = -1; }, "max_disparity"},
      {[](hdl::HwOptions& o) { o.dp_cells_per_clock = 0; }, "dp_cells_per_clock"},
      {[](hdl::HwOptions& o) { o.cpu_clock_hz = 0; }, "cpu_clock_hz"},
      {[](hdl::HwOptions& o) { o.cpu_cores = 0; }, "cpu_cores"},
      {[](hdl::HwOptions& o) { o.cpu_parallel_efficiency = 1.5; }, "cpu_parallel_efficiency"},
      {[](hdl::HwOptions& o) { o.cpu_cycles_per_selection = -1; }, "cpu_cycles_per_selection"},
      {[](hdl::HwOptions& o) { o.bram36_available = -1; }, "bram36_available"},
      {[](hdl::HwOptions& o) { o.segmenter.neighbours = true; }, "segmenter.neighbours"},
      {[](hdl::HwOptions& o) { o.segmenter.keep_spans = true; }, "segmenter.keep_spans"},
      {[](hdl::HwOptions& o) { o.segmenter.second_moments = false; }, "segmenter.second_moments"},
      {[](hdl::HwOptions& o) { o.segmenter.smoothing = 3; }, "smoothing"},
      {[](hdl::HwOptions& o) { o.min_segment_fraction = 1; }, "min_segment_fraction"},
  };
  for (const auto& [set, field] : bad) {
    hdl::HwOptions o;
    set(o);
    ExpectInvalid([&] { o.Check(); }, field);
    ExpectInvalid([&] { hdl::Estimate(64, 32, 3, 8, o); }, field);
  }
  hdl::HwOptions ok;
  EXPECT_NO_THROW(ok.Check());
}

TEST(HwOptions, FrameErrors) {
  const Image<std::uint8_t> img = hwtest::Noise(18, 6, 3, 1);
  hdl::HwOptions o;
  o.ppc = 4;
  o.partial_beats = false;  // 18 is not a multiple of 4
  ExpectInvalid([&] { hdl::Simulate(img.view(), img.view(), o); }, "does not divide the width");
  ExpectInvalid([&] { hdl::Estimate(18, 6, 3, 8, o); }, "does not divide the width");
  o.partial_beats = true;
  EXPECT_NO_THROW(hdl::Simulate(img.view(), img.view(), o));
  o.ppc = 2;
  o.partial_beats = false;
  EXPECT_NO_THROW(hdl::Simulate(img.view(), img.view(), o));
  const Image<std::uint8_t> other = hwtest::Noise(17, 6, 3, 1);
  ExpectInvalid([&] { hdl::Simulate(img.view(), other.view(), hdl::HwOptions{}); }, "left");
  const Image<float> f(8, 8, 1);
  EXPECT_THROW(hdl::Simulate(f.view(), f.view(), hdl::HwOptions{}), TypeMismatch);
  ExpectInvalid([&] { hdl::Estimate(0, 5, 3, 8, hdl::HwOptions{}); }, "width");
  ExpectInvalid([&] { hdl::Estimate(5, 5, 2, 8, hdl::HwOptions{}); }, "channels");
  ExpectInvalid([&] { hdl::Estimate(5, 5, 3, 12, hdl::HwOptions{}); }, "sample_bits");
  hdl::HwOptions tiny;
  tiny.max_cycles = 10;  // the deadlock guard
  ExpectInvalid([&] { hdl::Simulate(img.view(), img.view(), tiny); }, "max_cycles");
}

TEST(HwPresets, NamesValuesAndWarnings) {
  EXPECT_EQ(hdl::PresetNames(), (std::vector<std::string>{"z7020", "zu9eg"}));
  ExpectInvalid([] { hdl::Preset("virtex2"); }, "unknown hardware preset 'virtex2'; allowed: z7020, zu9eg");
  const hdl::HwPreset z = hdl::Preset("z7020");
  EXPECT_EQ(z.options.bram36_available, 140);
  EXPECT_DOUBLE_EQ(z.options.cpu_clock_hz, 667e6);
  EXPECT_LE(z.options.ppc, z.ppc_max);
  EXPECT_GE(z.options.clock_hz, z.clock_min_hz);
  EXPECT_LE(z.options.clock_hz, z.clock_max_hz);
  const hdl::HwPreset u = hdl::Preset("zu9eg");
  EXPECT_EQ(u.options.bram36_available, 912);
  EXPECT_EQ(u.ppc_max, 8);
  EXPECT_DOUBLE_EQ(u.options.cpu_clock_hz, 1.2e9);
  EXPECT_NO_THROW(z.options.Check());
  EXPECT_NO_THROW(u.options.Check());
  EXPECT_TRUE(hdl::PresetWarnings(u, u.options).empty());
  hdl::HwOptions fast = z.options;
  fast.clock_hz = 300e6;
  fast.ppc = 8;
  const std::vector<std::string> w = hdl::PresetWarnings(z, fast);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("300 MHz"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("8 pixels per clock"), std::string::npos) << w[1];
  // The warnings reach the report.
  const hdl::HwReport r = hdl::Estimate(64, 16, 3, 8, fast);
  EXPECT_EQ(r.warnings.size(), 2u);
  EXPECT_EQ(r.preset, "z7020");
}

TEST(HwOptions, SensorRateBeyondTheInput) {
  hdl::HwOptions o;
  o.clock_hz = 100e6;
  o.ppc = 1;
  o.sensor_fps = 1000;  // 1920x1080 at 1000 fps is 2 Gpx/s: far beyond 100 Mpx/s
  const hdl::HwReport slow = hdl::Estimate(1920, 1080, 3, 8, o);
  EXPECT_FALSE(slow.input_rate_ok);
  EXPECT_FALSE(slow.keeps_up);
  EXPECT_EQ(slow.limiting_stage, "processor");  // slower still than the input
  o.cpu_cycles_per_segment = o.cpu_cycles_per_graph_edge = o.cpu_cycles_per_selection = 0;
  o.cpu_cycles_per_run = o.cpu_cycles_per_point = o.cpu_cycles_per_frame = 0;
  o.paint_output = false;  // at the fastest line the painter (a clock more per row) would limit
  o.vblank = 2;            // and the filter's border beats and flush row need a little blanking
  const hdl::HwReport r = hdl::Estimate(1920, 1080, 3, 8, o);
  EXPECT_FALSE(r.input_rate_ok);
  EXPECT_FALSE(r.keeps_up);
  EXPECT_NE(r.limiting_stage.find("pixel input"), std::string::npos) << r.limiting_stage;
  o.sensor_fps = 30;
  o.vblank = 45;
  const hdl::HwReport ok = hdl::Estimate(1920, 1080, 3, 8, o);
  EXPECT_TRUE(ok.input_rate_ok);
  EXPECT_EQ(ok.line_cycles, static_cast<std::int64_t>(100e6 / (30.0 * 1125)));
}

}  // namespace
}  // namespace segstereo
