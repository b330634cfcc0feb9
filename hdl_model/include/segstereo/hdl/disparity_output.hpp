// Disparity output: once the frame's planes are known, the painter streams
// the left view's run map back from DDR (one run record per clock) and
// paints every run with its segment's plane, d = a x + b y + c by
// incremental addition, ppc pixels per clock. A beat leaves when every run
// it covers has been fetched (a run fetched in clock t is usable from t+1),
// so a row takes about max(beats, runs) + 1 clocks, plus paint_row_overhead.
// The output port is always ready (a display or a DMA into DDR).
#pragma once

#include <cstdint>
#include <vector>

#include "segstereo/hdl/stream.hpp"

namespace segstereo::hdl {

class DisparityOutput {
 public:
  // run_ends/row_offsets: RunLinker's run map (row y's runs end at
  // run_ends[row_offsets[y] .. row_offsets[y+1])).
  DisparityOutput(int width, int height, int ppc, int row_overhead, const std::vector<std::int32_t>* run_ends,
                  const std::vector<std::int64_t>* row_offsets);

  void Start(std::int64_t t);  // the first clock it paints
  void Tick(std::int64_t t);
  bool started(std::int64_t t) const { return start_ >= 0 && t >= start_; }
  bool done() const { return y_ >= height_; }
  std::int64_t last_beat_cycle() const { return last_beat_; }
  std::int64_t beats() const { return beats_out_; }

  StageCounters counters;

 private:
  int width_, height_, ppc_, overhead_, beats_per_row_;
  const std::vector<std::int32_t>* ends_;
  const std::vector<std::int64_t>* offsets_;
  std::int64_t start_ = -1;
  int y_ = 0;
  std::int64_t fetched_ = 0;      // runs of row y_ fetched
  std::int32_t covered_ = 0;      // pixels covered by runs fetched before this clock
  int emitted_ = 0;               // beats of row y_ out
  int overhead_left_ = 0;
  std::int64_t last_beat_ = -1, beats_out_ = 0;
};

}  // namespace segstereo::hdl
