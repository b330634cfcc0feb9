#include "segstereo/hdl/options.hpp"

#include <cmath>
#include <string>

#include "segstereo/errors.hpp"
#include "segstereo/stereo_matcher.hpp"

namespace segstereo::hdl {

namespace {

[[noreturn]] void Fail(const std::string& field, const std::string& rule, const std::string& got) {
  throw InvalidArgument("HwOptions." + field + " must be " + rule + ", got " + got);
}
std::string Str(double v) {
  std::string s = std::to_string(v);
  return s;
}
void AtLeast(const char* field, std::int64_t v, std::int64_t lo) {
  if (v < lo) Fail(field, ">= " + std::to_string(lo), std::to_string(v));
}
void NonNegativeFinite(const char* field, double v) {
  if (!(v >= 0) || !std::isfinite(v)) Fail(field, "finite and >= 0", Str(v));
}

}  // namespace

const char* DpEngineName(DpEngine e) { return e == DpEngine::kFabric ? "fabric" : "processor"; }

DpEngine ParseDpEngine(const std::string& name) {
  if (name == "fabric") return DpEngine::kFabric;
  if (name == "processor") return DpEngine::kProcessor;
  throw InvalidArgument("HwOptions.dp_engine must be 'fabric' or 'processor', got '" + name + "'");
}

SegmenterOptions HardwareSegmenterOptions() {
  SegmenterOptions o = MatcherSegmenterOptions();
  o.neighbours = false;
  o.keep_spans = false;
  return o;
}

void HwOptions::Check() const {
  if (!(clock_hz > 0) || !std::isfinite(clock_hz)) Fail("clock_hz", "a finite frequency > 0 Hz", Str(clock_hz));
  if (ppc != 1 && ppc != 2 && ppc != 4 && ppc != 8) Fail("ppc", "1, 2, 4 or 8 pixels per clock", std::to_string(ppc));
  AtLeast("hblank", hblank, 0);
  AtLeast("vblank", vblank, 0);
  NonNegativeFinite("sensor_fps", sensor_fps);
  try {
    segmenter.Check();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("HwOptions.segmenter: ") + e.what());
  }
  if (segmenter.neighbours)
    Fail("segmenter.neighbours", "false (the fabric builds no adjacency lists; the processor derives them)", "true");
  if (segmenter.keep_spans) Fail("segmenter.keep_spans", "false (the run map goes to DDR instead)", "true");
  if (!segmenter.second_moments)
    Fail("segmenter.second_moments", "true (the modelled fabric accumulates the sums of squares)", "false");
  if (!(min_segment_fraction >= 0 && min_segment_fraction < 1))
    Fail("min_segment_fraction", "in [0, 1)", Str(min_segment_fraction));
  AtLeast("input_fifo_depth", input_fifo_depth, 1);
  AtLeast("beat_fifo_depth", beat_fifo_depth, 1);
  AtLeast("raw_run_fifo_depth", raw_run_fifo_depth, 1);
  AtLeast("run_fifo_depth", run_fifo_depth, 1);
  AtLeast("segment_fifo_depth", segment_fifo_depth, 1);
  AtLeast("dp_row_queue_depth", dp_row_queue_depth, 1);
  AtLeast("merge_cycles", merge_cycles, 0);
  AtLeast("label_slots", label_slots, 0);
  AtLeast("max_runs_per_row", max_runs_per_row, 0);
  if (axi_bits < 32 || axi_bits > 1024) Fail("axi_bits", "in 32..1024", std::to_string(axi_bits));
  AtLeast("sampled_rows", sampled_rows, 1);
  AtLeast("candidates", candidates, 1);
  AtLeast("max_skip", max_skip, 0);
  if (!(min_run_fraction >= 0 && min_run_fraction <= 0.1)) Fail("min_run_fraction", "in [0, 0.1]", Str(min_run_fraction));
  NonNegativeFinite("slack", slack);
  if (!std::isfinite(min_disparity)) Fail("min_disparity", "finite", Str(min_disparity));
  if (std::isnan(max_disparity) || max_disparity < min_disparity)
    Fail("max_disparity", ">= min_disparity", Str(max_disparity));
  AtLeast("dp_cells_per_clock", dp_cells_per_clock, 1);
  AtLeast("dp_row_overhead", dp_row_overhead, 0);
  if (!(cpu_clock_hz > 0) || !std::isfinite(cpu_clock_hz))
    Fail("cpu_clock_hz", "a finite frequency > 0 Hz", Str(cpu_clock_hz));
  AtLeast("cpu_cores", cpu_cores, 1);
  if (!(cpu_parallel_efficiency >= 0 && cpu_parallel_efficiency <= 1))
    Fail("cpu_parallel_efficiency", "in [0, 1]", Str(cpu_parallel_efficiency));
  NonNegativeFinite("cpu_cycles_per_cell", cpu_cycles_per_cell);
  NonNegativeFinite("cpu_cycles_per_edge", cpu_cycles_per_edge);
  NonNegativeFinite("cpu_cycles_per_run", cpu_cycles_per_run);
  NonNegativeFinite("cpu_cycles_per_segment", cpu_cycles_per_segment);
  NonNegativeFinite("cpu_cycles_per_unit", cpu_cycles_per_unit);
  NonNegativeFinite("cpu_cycles_per_point", cpu_cycles_per_point);
  NonNegativeFinite("cpu_cycles_per_graph_edge", cpu_cycles_per_graph_edge);
  NonNegativeFinite("cpu_cycles_per_selection", cpu_cycles_per_selection);
  NonNegativeFinite("cpu_cycles_per_frame", cpu_cycles_per_frame);
  AtLeast("paint_row_overhead", paint_row_overhead, 0);
  AtLeast("bram36_available", bram36_available, 0);
  AtLeast("lutram_max_bits", lutram_max_bits, 0);
  AtLeast("lutram_max_depth", lutram_max_depth, 0);
  AtLeast("max_cycles", max_cycles, 0);
}

void CheckFrame(const HwOptions& o, int width, int height) {
  if (width < 1 || width > (1 << 23)) throw InvalidArgument("hdl: width must be in 1..8388608, got " + std::to_string(width));
  if (height < 1) throw InvalidArgument("hdl: height must be >= 1, got " + std::to_string(height));
  if (!o.partial_beats && width % o.ppc != 0)
    throw InvalidArgument("HwOptions.ppc = " + std::to_string(o.ppc) + " does not divide the width " +
                          std::to_string(width) + " (partial_beats = false requires full beats)");
}

}  // namespace segstereo::hdl
