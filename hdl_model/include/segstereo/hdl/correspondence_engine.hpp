// The correspondence engine: the scanline edge DP (scanline_matcher.hpp) on
// the sampled rows, in the fabric or on the processor, and the processor
// that does the segment-level work after the frame.
//
// DP cost model: a sampled row pair with nl left and nr right edges has
// cells = sum over left edges of their candidate windows (at most
// `candidates` right edges at disparity >= min_disparity - slack, nearest
// first); each cell looks at (max_skip+1)^2 predecessors. The edges are the
// boundaries between the row's runs after the matcher's short-run absorption
// (runs shorter than min_run_fraction * width join the closer-coloured
// neighbour), at x0 - 1/2. The model counts them exactly on its own runs;
// when a frame workload (from the matcher) gives the cell total, each row's
// cells are scaled so that the frame total matches it (the matcher also
// joins the runs of small-segment groups, which a streaming fabric cannot
// know yet).
//   fabric:    ceil(cells / dp_cells_per_clock) + nl + dp_row_overhead clocks per row
//   processor: cells * cpu_cycles_per_cell + (nl + nr) * cpu_cycles_per_edge processor cycles
// The processor is one server: jobs run to completion in arrival order
// (DP rows as they arrive, then the frame's segment-level job).
#pragma once

#include <cstdint>
#include <deque>
#include <limits>

#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/run_linker.hpp"
#include "segstereo/hdl/stream.hpp"

namespace segstereo::hdl {

struct DpRowCost {
  std::int64_t cells = 0, left_edges = 0, right_edges = 0;
};

struct DpModel {
  int width = 1;
  int channels = 3;
  double intensity_scale = 1.0;  // input units per 8-bit level
  int candidates = 32;
  double min_disparity = 0.0, max_disparity = std::numeric_limits<double>::infinity(), slack = 1.0;
  int min_run_length = 1;        // MinRunLength(min_run_fraction, width)
};

// Cells and edges of one sampled row pair under the DP's candidate rule.
DpRowCost ModelRowCost(const CapturedRow& left, const CapturedRow& right, const DpModel& model);

class Processor {
 public:
  enum Kind { kDpRow = 0, kFrame = 1 };
  // fabric_per_cpu_cycle = clock_hz / cpu_clock_hz.
  explicit Processor(double fabric_per_cpu_cycle) : ratio_(fabric_per_cpu_cycle) {}

  void Submit(std::int64_t t, double cpu_cycles, Kind kind);
  void Tick(std::int64_t t);
  bool Idle(std::int64_t t) const { return queue_.empty() && t > busy_until_; }
  std::int64_t NextEvent(std::int64_t t) const;
  std::int64_t done(Kind k) const { return done_[k]; }
  std::int64_t frame_done_cycle() const { return frame_done_; }
  std::int64_t last_done(Kind k) const { return last_done_[k]; }  // last cycle of the last job of that kind
  double cpu_cycles() const { return cpu_cycles_; }

  StageCounters counters;

 private:
  struct Job {
    std::int64_t cycles;
    Kind kind;
  };
  double ratio_;
  std::deque<Job> queue_;
  std::int64_t busy_until_ = -1;
  bool running_ = false;
  Kind running_kind_ = kDpRow;
  std::int64_t done_[2] = {0, 0};
  std::int64_t frame_done_ = -1;
  std::int64_t last_done_[2] = {-1, -1};
  double cpu_cycles_ = 0;
};

struct DpEngineConfig {
  bool fabric = true;
  int cells_per_clock = 32;
  int row_overhead = 16;
  double cpu_cycles_per_cell = 80, cpu_cycles_per_edge = 60;
  double cell_scale = 1.0;  // workload cells / model cells
  DpModel model;
};

class DpUnit {
 public:
  explicit DpUnit(const DpEngineConfig& config) : cfg_(config) {}

  void Tick(std::int64_t t, Channel<CapturedRow>& left, Channel<CapturedRow>& right, Processor& cpu);
  bool Idle(std::int64_t t) const { return t > busy_until_; }
  std::int64_t NextEvent(std::int64_t t) const { return t <= busy_until_ ? busy_until_ + 1 : t + 1; }
  std::int64_t rows_dispatched() const { return rows_; }
  const DpRowCost& total() const { return total_; }
  double scaled_cells() const { return scaled_cells_; }
  int peak_left_edges() const { return peak_edges_; }

  StageCounters counters;

 private:
  DpEngineConfig cfg_;
  std::int64_t busy_until_ = -1;
  std::int64_t rows_ = 0;
  DpRowCost total_;
  double scaled_cells_ = 0;
  int peak_edges_ = 0;
};

}  // namespace segstereo::hdl
