// Transition-pixel absorption (docs/SEGMENTER.md rule 4), one run per clock.
//
// Micro-architecture: a window of three runs with a one-run delay. When run
// k arrives, run k-1 is decided (a single pixel whose value lies between
// the last pixel of run k-2 and the first pixel of run k joins the closer
// neighbour, ties left), which settles whether runs k-2 and k-1 are joined
// (run k-2 goes right or run k-1 goes left); the joined run accumulates in
// one register and leaves when its right end is settled. So a run leaves
// two runs after its last member arrived, or at the end of the row, where
// the last input run can release up to three runs (one per clock; the input
// waits). Disabled: a pass-through register.
#pragma once

#include <array>
#include <cstdint>

#include "segstereo/hdl/channel.hpp"
#include "segstereo/hdl/stream.hpp"

namespace segstereo::hdl {

class TransitionAbsorber {
 public:
  TransitionAbsorber(int channels, bool enabled);

  void Tick(std::int64_t t, Channel<RunRecord>& in, Channel<RunRecord>& out);
  bool Idle() const { return head_ == count_; }
  std::int64_t runs_out() const { return runs_out_; }

  StageCounters counters;

 private:
  enum class Dir { kNone, kLeft, kRight };
  void Process(const RunRecord& r);
  void Emit(const RunRecord& r);
  Dir Decide(const RunRecord& left, const RunRecord& pixel, const RunRecord& right) const;
  static void Append(RunRecord& acc, const RunRecord& r);

  int ch_;
  bool enabled_;
  bool has_acc_ = false, has_pend_ = false;
  RunRecord acc_, pend_;      // the joined run being built; the run awaiting its decision
  Dir dec_prev_ = Dir::kNone; // decision of acc_'s last member
  std::array<RunRecord, 3> pending_{};
  int head_ = 0, count_ = 0;
  std::int64_t runs_out_ = 0;
};

}  // namespace segstereo::hdl
