// Options of the cycle-level hardware model (docs/HARDWARE.md): the clock,
// the pixel interface, the segmenter's hardware configuration, FIFO depths,
// table sizes, the correspondence engine's cost model and the memory
// technology. Plain struct; Check() throws InvalidArgument naming the field.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "segstereo/segmenter.hpp"

namespace segstereo::hdl {

// Where the scanline DP of the correspondence runs.
enum class DpEngine {
  kFabric,     // a systolic array in the FPGA fabric: dp_cells_per_clock cells per fabric clock
  kProcessor,  // the embedded processor: cpu_cycles_per_cell processor cycles per cell
};
const char* DpEngineName(DpEngine e);  // "fabric" / "processor"
DpEngine ParseDpEngine(const std::string& name);  // throws InvalidArgument

// The segmenter configuration the hardware implements: the matcher's
// settings (MatcherSegmenterOptions) without the two outputs the scanline
// correspondence never reads and the fabric does not build: adjacency lists
// (neighbours) and spans. Edge samples are not computed by the hardware
// either (the model's segments leave them empty); every other descriptor
// field is bit-exact.
SegmenterOptions HardwareSegmenterOptions();

struct HwOptions {
  // The preset these options came from (presets.hpp), for the report and
  // its warnings; "" = custom.
  std::string preset;

  // ---- clock and pixel interface
  // Fabric clock, Hz. > 0 (presets: z7020 100-150 MHz, zu9eg 200-300 MHz).
  double clock_hz = 200e6;
  // Pixels per clock on the input stream and through the filter and run
  // detector: 1, 2, 4 or 8.
  int ppc = 4;
  // A row whose width is not a multiple of ppc ends with a partial beat (a
  // keep mask, as AXI4-Stream TKEEP). false: such widths are an error.
  bool partial_beats = true;
  // Horizontal blanking after every row, fabric cycles. >= 0. Used when
  // sensor_fps is 0; otherwise the line period follows from sensor_fps.
  int hblank = 0;
  // Vertical blanking after every frame, lines. >= 0.
  int vblank = 0;
  // The sensor's frame rate, frames/s. 0: the sensor runs at the fabric
  // clock (line = ceil(width/ppc) + hblank cycles). > 0: the line period is
  // floor(clock_hz / (sensor_fps * (height + vblank))) cycles, which must
  // leave room for the ceil(width/ppc) active beats (else the input alone
  // cannot keep up: the report says so and the model runs the fastest line).
  double sensor_fps = 0.0;

  // ---- the segmenter (its hardware configuration, see above)
  SegmenterOptions segmenter = HardwareSegmenterOptions();
  // The matcher raises the segmenter's min_segment_area to
  // ceil(min_segment_fraction * pixels) (MatcherOptions); the model does
  // the same so that Segment::small agrees with the matcher. [0, 1).
  double min_segment_fraction = 2e-5;

  // ---- FIFO depths, entries (>= 1). A full FIFO stalls its producer.
  int input_fifo_depth = 512;     // sensor -> filter, beats (the sensor cannot wait: a stall here is lost data)
  int beat_fifo_depth = 2;        // filter -> run detector, beats
  int raw_run_fifo_depth = 16;    // run detector -> transition absorber, runs
  int run_fifo_depth = 64;        // absorber -> linker, runs
  int segment_fifo_depth = 64;    // closer -> descriptor writer, closed segments
  int dp_row_queue_depth = 2;     // sampled rows waiting for the DP, rows (per view)

  // ---- back end (linking, label table, closing)
  // Extra cycles a label merge costs the linker (read both accumulator
  // records, write the sum). >= 0.
  int merge_cycles = 1;
  // true: the end-of-row job (label resolution, closing, frees) of row y
  // runs while row y+1 is linked (3 run-table banks); false: after it (2 banks).
  bool overlap_end_of_row = true;
  // Label table depth, slots. 0: the worst case 2 * width (a live label has
  // a run in the previous or the current row). >= 0.
  int label_slots = 0;
  // Run-table depth, runs per row. 0: the worst case, width. >= 0.
  int max_runs_per_row = 0;
  // DDR write port width, bits (a closed segment takes ceil(descriptor bits
  // / axi_bits) beats to write). 32 .. 1024.
  int axi_bits = 128;

  // ---- correspondence: the scanline DP (scanline_matcher.hpp) on sampled rows
  int sampled_rows = 240;          // as MatcherOptions::sampled_rows, >= 1
  int candidates = 32;             // as ScanlineOptions::candidates, >= 1
  int max_skip = 3;                // as ScanlineOptions::max_skip, >= 0
  double min_run_fraction = 0.003; // MatcherOptions::min_run_fraction (same default), [0, 0.1]
  double slack = 1.0;              // as ScanlineOptions::slack, >= 0
  double min_disparity = 0.0;      // pixels, finite
  double max_disparity = std::numeric_limits<double>::infinity();  // pixels, >= min_disparity
  bool census = true;              // the DP uses the 5x5 census of the edge pixels (4 grey line buffers)
  DpEngine dp_engine = DpEngine::kFabric;
  // Fabric DP: cells per fabric clock (a systolic array of this many
  // processing elements, each evaluating the (max_skip+1)^2 predecessors of
  // one cell per clock). >= 1.
  int dp_cells_per_clock = 32;
  // Fabric DP: fixed cycles per sampled row (edge load, pipeline fill,
  // traceback start); the traceback adds one cycle per left edge. >= 0.
  int dp_row_overhead = 16;

  // ---- the embedded processor (segment-level work; the DP when dp_engine = kProcessor)
  double cpu_clock_hz = 1.2e9;  // > 0
  // Cores sharing the work (rows of the DP and the segment-level stages are
  // independent enough to split) and how well they share it: throughput =
  // 1 + (cpu_cores - 1) * cpu_parallel_efficiency single-core equivalents.
  int cpu_cores = 1;                      // >= 1
  double cpu_parallel_efficiency = 0.75;  // [0, 1]
  // Processor cycles per unit of work (>= 0). Defaults: the software
  // matcher's stage times per unit measured on the Middlebury 2014 Q scenes
  // on the x86 machine of docs/HARDWARE.md, times 3 for the lower
  // instructions per clock of a Cortex-A53/A9 (an estimate: override with
  // measurements on the target).
  double cpu_cycles_per_cell = 500;         // one DP cell, incl. its share of edge preparation
  double cpu_cycles_per_edge = 0;           // per edge of a sampled row (0: inside the per-cell figure)
  double cpu_cycles_per_run = 20;           // per run of the left run map (adjacency from the runs)
  double cpu_cycles_per_segment = 1350;     // per segment of either view (descriptor, grouping)
  double cpu_cycles_per_unit = 0;           // per group (0: inside the graph figure)
  double cpu_cycles_per_point = 60;         // per plane-fit point
  double cpu_cycles_per_graph_edge = 1700;  // per adjacency of the unit graph (weights, fill)
  double cpu_cycles_per_selection = 2200;   // per plane-selection evaluation (re-measured with 64-512 samples per unit, Q to 6 MP: the same; docs/HARDWARE.md)
  // Fixed processor cycles per frame (interrupt, DMA set-up, cache
  // maintenance). >= 0.
  double cpu_cycles_per_frame = 200000;

  // ---- disparity output: the painter streams the left run map from DDR
  // and paints each run with its plane, ppc pixels per clock.
  bool paint_output = true;
  int paint_row_overhead = 4;  // cycles per row (plane-table fetch, pipeline), >= 0

  // ---- memory technology (Xilinx 7-series / UltraScale block RAM)
  int bram36_available = 912;  // BRAM36 blocks of the device, >= 0
  // Buffers of at most lutram_max_bits bits, or at most lutram_max_depth
  // words deep (shallow FIFOs: SRL / RAM64 primitives), are left to
  // distributed RAM or registers and not counted as block RAM. >= 0.
  int lutram_max_bits = 2048;
  int lutram_max_depth = 64;

  // ---- simulation
  // Keep the emitted segments of both views in the report (tests).
  bool keep_segments = false;
  // Abort (InvalidArgument) after this many simulated cycles; 0: 50 x the
  // sensor's frame period + 10^7 (a deadlock guard).
  std::int64_t max_cycles = 0;

  // Throws InvalidArgument naming the first field out of range.
  void Check() const;
};

// The short-run length in pixels: the matcher absorbs runs shorter than the
// unrounded min_run_fraction * width (AbsorbShortRuns), which for integer run
// lengths is shorter than its ceiling. At least 1 (1: nothing absorbed).
inline int MinRunLength(double fraction, int width) {
  return std::max(1, static_cast<int>(std::ceil(fraction * width)));
}

// Frame-dependent checks (ppc and the width, table depths): InvalidArgument.
void CheckFrame(const HwOptions& options, int width, int height);

}  // namespace segstereo::hdl
