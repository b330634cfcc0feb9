// The cycle-level simulation of the whole pipeline on one stereo pair.
//
// Per view (both views have their own front end, clocked together): sensor
// -> input FIFO -> filter -> beat FIFO -> run detector -> raw run FIFO ->
// transition absorber -> run FIFO -> linker (label table, run tables) ->
// closer -> closed-segment FIFO -> descriptor writer. The linker's sampled
// rows go to a DP queue per view; the DP engine (fabric or processor) takes
// row pairs from both; when both views' segments are written and the DP is
// done, the processor runs the frame's segment-level job; then the painter
// streams the disparity out. Every module ticks once per clock, downstream
// first (channel.hpp); idle stretches (blanking, the processor's job) are
// skipped without changing any result.
//
// The frame is simulated twice: with unbounded FIFOs (their high water is
// the depth that never stalls, and the model's DP cell count, used to scale
// a given workload) and with the configured depths (everything else).
#pragma once

#include "segstereo/hdl/options.hpp"
#include "segstereo/hdl/report.hpp"
#include "segstereo/hdl/workload.hpp"
#include "segstereo/image.hpp"

namespace segstereo::hdl {

// left/right: same size, channels and type (uint8/uint16; 1, 3 or 4
// channels; any stride). workload: the frame's correspondence work (e.g.
// MeasureWorkload); nullptr: the model's estimate. Throws InvalidArgument /
// TypeMismatch for bad options or images.
HwReport Simulate(const ImageView& left, const ImageView& right, const HwOptions& options,
                  const FrameWorkload* workload = nullptr);

// The line period the options give for a frame (sensor_fps or hblank), and
// whether the requested sensor rate leaves room for the active beats.
struct LineTiming {
  std::int64_t beats_per_row = 0;
  std::int64_t line_cycles = 0;
  std::int64_t frame_cycles = 0;
  bool input_rate_ok = true;
};
LineTiming ComputeLineTiming(const HwOptions& options, int width, int height);

// The sampled rows of the correspondence (as StereoMatcher picks them).
std::vector<bool> SampledRows(int height, int sampled_rows);

// The segmenter's min_segment_area as the matcher raises it for a frame.
std::int64_t MatcherMinArea(const HwOptions& options, int width, int height);

}  // namespace segstereo::hdl
