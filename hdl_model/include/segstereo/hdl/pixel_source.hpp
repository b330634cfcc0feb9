// The sensor: one beat of ppc pixels per clock along each row, then
// horizontal blanking; rows one line period apart; vertical blanking after
// the frame (the next frame's first beat is due one frame period after this
// one's).
//
// A real sensor cannot wait. When the input FIFO is full the model holds the
// beat (and counts an overflow cycle: in hardware, lost pixels) and emits it
// as soon as there is room, later beats no earlier than their own schedule.
#pragma once

#include <cstdint>

#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/stream.hpp"
#include "segstereo/image.hpp"

namespace segstereo::hdl {

class PixelSource {
 public:
  // image: uint8/uint16, 1, 3 or 4 channels (alpha dropped); ppc 1..8;
  // line_cycles >= ceil(width / ppc).
  PixelSource(const ImageView& image, int ppc, std::int64_t line_cycles);

  void Tick(std::int64_t t, Channel<PixelBeat>& out);

  bool done() const { return next_ >= total_beats_; }
  std::int64_t NextDue() const;         // cycle the next beat is due (kNever when done)
  int beats_per_row() const { return beats_per_row_; }
  int channels() const { return channels_; }  // channels on the stream: 1 or 3
  std::int64_t first_beat_cycle() const { return first_beat_; }
  std::int64_t last_beat_cycle() const { return last_beat_; }
  std::int64_t overflow_cycles() const { return counters.stall; }

  StageCounters counters;

 private:
  PixelBeat MakeBeat(std::int64_t k) const;

  ImageView image_;
  int ppc_;
  std::int64_t line_cycles_;
  int beats_per_row_;
  int channels_;
  std::int64_t total_beats_;
  std::int64_t next_ = 0;  // next beat index (row-major)
  std::int64_t first_beat_ = -1, last_beat_ = -1;
};

}  // namespace segstereo::hdl
