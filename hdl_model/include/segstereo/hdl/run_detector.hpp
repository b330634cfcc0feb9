// Run detection (docs/SEGMENTER.md rule 3), ppc pixels per clock.
//
// Micro-architecture: a ppc-stage comparator chain. Stage i holds the run
// state (n, S_c, the previous pixel) after pixel i-1 of the beat and
// decides pixel i: it continues the run iff for every channel
// |p*n - S| <= T_run*n and |p - q| <= T_step (a multiplier and two
// comparators per channel and stage), else it closes the run and starts a
// new one. The chain's state is registered between beats, so one beat is
// decided per clock. Closed runs (with their sums, sums of squares, first and
// last pixel) leave through one output port, one per clock: a beat that
// closes k runs occupies the detector max(1, k) cycles (the row's final run
// is closed by its last beat). The beat-level fast path of the software
// (8-pixel blocks) is an implementation detail and has no counterpart here.
#pragma once

#include <array>
#include <cstdint>

#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/stream.hpp"

namespace segstereo::hdl {

class RunDetector {
 public:
  // channels 1 or 3; thresholds already scaled to the input range (T').
  RunDetector(int channels, std::int64_t t_run, std::int64_t t_step);

  void Tick(std::int64_t t, Channel<PixelBeat>& in, Channel<RunRecord>& out);
  bool Idle() const { return head_ == count_; }
  std::int64_t runs() const { return runs_; }

  StageCounters counters;

 private:
  void Process(const PixelBeat& beat);
  void Close(std::int32_t x1, bool last_in_row, bool last_in_frame);

  int ch_;
  std::int64_t t_run_, t_step_;
  // The run being built.
  std::int32_t y_ = 0, x0_ = 0;
  std::int64_t n_ = 0;
  std::array<std::int64_t, kMaxStreamChannels> s_{}, q_{};
  std::array<std::uint16_t, kMaxStreamChannels> first_{}, prev_{};
  // Runs closed by the last beat, waiting for the output port.
  std::array<RunRecord, kMaxPpc + 1> pending_{};
  int head_ = 0, count_ = 0;
  std::int64_t runs_ = 0;
};

}  // namespace segstereo::hdl
