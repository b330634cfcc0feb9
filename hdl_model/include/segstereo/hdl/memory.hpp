// On-chip memory: the buffers of the pipeline with their widths and depths
// as formulas of the frame and the options, and their mapping onto Xilinx
// 7-series / UltraScale block RAM.
//
// Block RAM aspect ratios (depth x width; the 9/18/36/72-bit widths include
// the parity bits, usable as data):
//   RAMB18: 16K x 1, 8K x 2, 4K x 4, 2K x 9, 1K x 18, 512 x 36 (simple dual port only)
//   RAMB36: 32K x 1, 16K x 2, 8K x 4, 4K x 9, 2K x 18, 1K x 36, 512 x 72 (simple dual port only)
// A buffer of `depth` words of `width` bits needs ceil(depth / D) x
// ceil(width / W) blocks in configuration D x W; the cheapest configuration
// is used (true-dual-port buffers cannot use the 36/72-bit ones). A RAMB36
// is two RAMB18 halves, so the device total counts each buffer as
// min(RAMB18 count, 2 x RAMB36 count) halves. Buffers of at most
// lutram_max_bits bits or lutram_max_depth words are left to distributed
// RAM or registers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "segstereo/hdl/options.hpp"

namespace segstereo::hdl {

struct BramMapping {
  int bram18 = 0;  // blocks if built from RAMB18 only
  int bram36 = 0;  // blocks if built from RAMB36 only
};
BramMapping MapToBram(std::int64_t width_bits, std::int64_t depth, bool true_dual_port);

// Bits to hold every integer in [0, max_value] (at least 1).
int BitsFor(double max_value);

struct FrameFormat {
  int width = 1, height = 1;
  int in_channels = 3;    // channels on the input stream: 1 or 3 (alpha dropped)
  int work_channels = 3;  // after the filter: 1 (grey) or 3 (colour)
  int sample_bits = 8;    // 8 (uint8) or 16 (uint16)
};

// Field widths of the records, in bits.
struct FieldWidths {
  int x = 0, y = 0, label = 0;
  int run_sum = 0, run_sum_sq = 0;      // per channel, over one run
  int seg_sum = 0, seg_sum_sq = 0;      // per channel, over one segment
  int area = 0, sum_x = 0, sum_y = 0, count = 0, id = 0, stamp = 0;
  int input_beat = 0, work_beat = 0;    // a beat with its flags
  int raw_run = 0, run = 0;             // run records on the FIFOs
  int run_table = 0;                    // a run-table entry (end, sums, label)
  int union_find = 0, accumulators = 0; // label-table entries
  int descriptor = 0;                   // a closed segment
  int dp_row_entry = 0;                 // a captured run of a sampled row
  int dp_traceback = 0;                 // per DP cell
  int dp_edge = 0;                      // an edge of a sampled row
};
FieldWidths ComputeFieldWidths(const HwOptions& options, const FrameFormat& format);

struct BufferReport {
  std::string name;
  std::string stage;            // the module that owns it
  int instances = 1;            // copies (views, line buffers, banks)
  std::int64_t width_bits = 0;  // per word
  std::int64_t depth = 0;       // words per instance
  bool true_dual_port = false;
  std::int64_t bits = 0;        // instances x width x depth
  bool lutram = false;          // small: distributed RAM / registers, no block RAM
  int bram18 = 0;               // RAMB18-only mapping, all instances
  int bram36 = 0;               // RAMB36-only mapping, all instances
  int bram18_units = 0;         // what the device total counts (RAMB18 halves)
  std::int64_t peak_used = -1;  // words in use at the peak (simulation); -1 unknown
  std::string formula;          // depth x width as a formula
};

// Label-table depth and run-table depth the options resolve to.
int LabelSlots(const HwOptions& options, int width);
int RunTableDepth(const HwOptions& options, int width);
// Edges a sampled row can have after short-run absorption (DP buffers).
int MaxDpEdges(const HwOptions& options, int width);

std::vector<BufferReport> PlanMemory(const HwOptions& options, const FrameFormat& format);

struct MemoryTotals {
  std::int64_t bits = 0;
  std::int64_t bram18_units = 0;
  int bram36 = 0;  // ceil(bram18_units / 2)
};
MemoryTotals SumMemory(const std::vector<BufferReport>& buffers);

}  // namespace segstereo::hdl
