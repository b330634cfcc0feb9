// Channel reduction and separable binomial smoothing, ppc pixels per clock,
// with 2r line buffers (r = smoothing radius). The rules are LineFilter's
// (line_filter.hpp, docs/SEGMENTER.md rule 2): grey = (r + 2g + b + 2) >> 2
// or the colour channels as they are; vertical sums over 2r+1 rows, then
// horizontal sums over 2r+1 columns (replicated borders), one rounding.
//
// Micro-architecture, per clock: read the 2r buffered rows at the beat's
// columns, add the current beat (vertical sums, exact), write the beat into
// the buffer of the oldest row, and produce one output beat from a window of
// 2r horizontal context pixels: output beat b - h of row y - r is ready when
// input beat b of row y arrives, h = ceil(r / ppc). The last h beats of each
// output row (the right border) are produced after the row's last input
// beat, one per clock, and the input waits meanwhile (hidden when the
// horizontal blanking is at least h cycles). At the frame end the last r
// rows are produced from the line buffers alone (r x ceil(width/ppc) cycles).
// r = 0: reduction only, one beat per clock.
#pragma once

#include <cstdint>
#include <vector>

#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/stream.hpp"

namespace segstereo::hdl {

class LineFilterStage {
 public:
  // in_channels: 1 or 3 (the stream's); colour: keep 3 channels (else grey).
  LineFilterStage(int width, int height, int in_channels, bool colour, int smoothing, int ppc);

  void Tick(std::int64_t t, Channel<PixelBeat>& in, Channel<PixelBeat>& out);

  // Nothing owed (no tail or flush beats pending).
  bool Idle() const { return owed_row_ < 0; }
  bool done() const { return next_out_row_ >= height_; }
  int work_channels() const { return wch_; }
  int radius() const { return r_; }

  StageCounters counters;

 private:
  void Absorb(const PixelBeat& beat);          // reduce, store, vertical sums
  void VerticalSums(int yo, int x_begin, int x_end);
  PixelBeat Produce(int yo, int b) const;      // output beat b of row yo
  void StartFlushIfNeeded();

  int width_, height_, in_ch_, wch_, r_, ppc_, beats_, h_;
  bool colour_;
  std::vector<std::uint16_t> ring_;   // 2r+1 reduced rows (the 2r line buffers and the row being written)
  std::vector<std::uint32_t> vsum_;   // vertical sums of the output row being produced
  std::uint32_t weights_[5] = {};
  int shift_ = 0;
  bool input_done_ = false;
  int next_out_row_ = 0;              // output rows before this one are complete
  int owed_row_ = -1, owed_next_ = 0; // tail or flush beats owed: row, next beat
};

}  // namespace segstereo::hdl
