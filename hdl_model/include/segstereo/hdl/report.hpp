// What the simulation (simulator.hpp) and the analytic estimate
// (analytic.hpp) report. Times are fabric clock cycles unless named
// otherwise; "per frame" is the steady state with the same frame repeated.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "segstereo/hdl/memory.hpp"
#include "segstereo/hdl/workload.hpp"
#include "segstereo/segment.hpp"

namespace segstereo::hdl {

struct StageReport {
  std::string name;             // e.g. "linker (left)"
  std::string clock = "fabric"; // "fabric" or "processor" (its cycles are still given in fabric cycles)
  std::int64_t busy_cycles = 0;
  std::int64_t stall_cycles = 0;   // had work, output full (back-pressure from downstream); sensor: overflow
  std::int64_t hazard_cycles = 0;  // waited on a structural hazard of its own (linker: the end-of-row job)
  std::int64_t first_active = -1, last_active = -1;
  // Cycles this stage occupies per frame, the bound it puts on the frame
  // period: busy + hazard cycles (a stage decoupled by FIFOs and banks can
  // overlap consecutive frames); the sensor's frame period for the input.
  std::int64_t period_cycles = 0;
};

struct FifoReport {
  std::string name;                // e.g. "run FIFO (left)"
  int depth = 0;                   // configured, entries
  std::int64_t width_bits = 0;
  std::int64_t high_water = 0;     // most entries at once with the configured depth
  std::int64_t required_depth = 0; // high water with unbounded FIFOs: the depth that never stalls
  std::int64_t stall_cycles = 0;   // cycles its producer waited because it was full
};

struct ViewStats {
  std::int64_t raw_runs = 0;         // runs before transition absorption
  std::int64_t runs = 0;             // runs after it (what is linked)
  std::int64_t pairs = 0;            // overlapping (run, previous run) pairs examined
  std::int64_t merges = 0;
  std::int64_t find_hops = 0;        // parent links followed (linker and closer)
  std::int64_t segments = 0;
  std::int64_t matchable = 0;        // segments with area >= the matcher's minimum
  int peak_runs_per_row = 0;
  int peak_live_labels = 0;
  int label_slots_used = 0;          // slots ever allocated (== SegmenterStats::label_table_size)
  int peak_closes_per_row = 0;
  std::int64_t closes_at_end = 0;    // segments the final job closed (open after the last row)
};

struct HwReport {
  std::string mode = "simulation";   // or "analytic"
  std::string preset;                // "" = custom
  int width = 0, height = 0, ppc = 1;
  int in_channels = 3, work_channels = 3, sample_bits = 8;
  double clock_hz = 0;
  std::string dp_engine;
  // sensor
  std::int64_t beats_per_row = 0;
  std::int64_t line_cycles = 0;          // line period
  std::int64_t sensor_frame_cycles = 0;  // (height + vblank) x line period
  double sensor_fps = 0;                 // clock / sensor_frame_cycles
  bool input_rate_ok = true;             // the requested sensor rate leaves room for the active beats
  // throughput
  std::int64_t cycles_per_frame = 0;     // steady-state frame period: max over the stages' periods
  double fps = 0;                        // clock / cycles_per_frame
  bool keeps_up = false;                 // nothing slower than the sensor, no input overflow
  std::string limiting_stage;
  // latency: from the frame's last pixel to its last segment matched
  std::int64_t last_pixel_cycle = 0;
  std::int64_t front_end_done_cycle = 0; // every segment of both views written
  std::int64_t dp_done_cycle = 0;        // the last sampled row's DP finished
  std::int64_t matched_cycle = 0;        // the processor finished the frame's segment-level work
  std::int64_t output_done_cycle = 0;    // the last disparity beat left (paint_output)
  std::int64_t latency_cycles = 0;
  double latency_lines = 0, latency_us = 0;
  std::int64_t output_latency_cycles = 0;  // last pixel in to last disparity pixel out
  double output_latency_us = 0;
  // stages, FIFOs, memory
  std::vector<StageReport> stages;
  std::vector<FifoReport> fifos;
  std::vector<BufferReport> buffers;
  std::int64_t on_chip_bits = 0;
  std::int64_t bram18_units = 0;
  int bram36 = 0;
  int bram36_available = 0;
  bool fits = true;                      // bram36 <= available, and the observed tables fit their depths
  // stream statistics
  ViewStats left, right;
  std::int64_t sampled_rows = 0;
  std::int64_t dp_model_cells = 0;       // the model's count on its own runs
  std::int64_t dp_left_edges = 0, dp_right_edges = 0;
  double dp_cells = 0;                   // priced cells (scaled to the workload's total when given)
  FrameWorkload workload;                // priced segment-level work
  double cpu_cycles = 0;                 // processor cycles per frame (DP rows + segment-level job)
  double cpu_busy_s = 0;                 // the same in seconds
  std::int64_t ddr_bytes_per_frame = 0;  // descriptors + run map + sampled rows written to DDR
  std::int64_t simulated_cycles = 0;     // clock cycles covered (both passes)
  std::int64_t ticked_cycles = 0;        // of those, cycles actually ticked (idle stretches are skipped)
  std::vector<std::string> warnings;
  // keep_segments
  std::vector<Segment> left_segments, right_segments;
};

}  // namespace segstereo::hdl
