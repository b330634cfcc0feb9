#include "segstereo/hdl/transition_absorber.hpp"

#include <algorithm>
#include <cstdlib>

#include "segstereo/errors.hpp"

namespace segstereo::hdl {

TransitionAbsorber::TransitionAbsorber(int channels, bool enabled) : ch_(channels), enabled_(enabled) {
  if (channels != 1 && channels != 3) throw InvalidArgument("TransitionAbsorber: channels must be 1 or 3");
}

TransitionAbsorber::Dir TransitionAbsorber::Decide(const RunRecord& left, const RunRecord& pixel,
                                                   const RunRecord& right) const {
  if (pixel.x1 - pixel.x0 != 1) return Dir::kNone;
  std::int32_t dl = 0, dr = 0;
  for (int c = 0; c < ch_; ++c) {
    const std::size_t k = static_cast<std::size_t>(c);
    const std::int32_t l = left.last[k], v = pixel.first[k], r = right.first[k];
    if (v < std::min(l, r) || v > std::max(l, r)) return Dir::kNone;
    dl += std::abs(v - l);
    dr += std::abs(v - r);
  }
  return dl <= dr ? Dir::kLeft : Dir::kRight;
}

void TransitionAbsorber::Append(RunRecord& acc, const RunRecord& r) {
  acc.x1 = r.x1;
  for (std::size_t c = 0; c < kMaxStreamChannels; ++c) {
    acc.sum[c] += r.sum[c];
    acc.sum_sq[c] += r.sum_sq[c];
  }
  acc.last = r.last;
  acc.last_in_row = r.last_in_row;
  acc.last_in_frame = r.last_in_frame;
}

void TransitionAbsorber::Emit(const RunRecord& r) {
  pending_[static_cast<std::size_t>(count_++)] = r;
  ++runs_out_;
}

void TransitionAbsorber::Process(const RunRecord& r) {
  head_ = count_ = 0;
  if (!enabled_) {
    Emit(r);
    return;
  }
  if (!has_pend_) {  // first run of the row
    pend_ = r;
    has_pend_ = true;
    dec_prev_ = Dir::kNone;
  } else {
    // pend_ (run k-1) has both neighbours now; acc_ ends with run k-2.
    const Dir d = has_acc_ ? Decide(acc_, pend_, r) : Dir::kNone;
    if (!has_acc_) {
      acc_ = pend_;
      has_acc_ = true;
    } else if (dec_prev_ == Dir::kRight || d == Dir::kLeft) {
      Append(acc_, pend_);
    } else {
      Emit(acc_);
      acc_ = pend_;
    }
    pend_ = r;
    dec_prev_ = d;
  }
  if (r.last_in_row) {  // the last run has no right neighbour: it goes nowhere
    if (!has_acc_) {
      Emit(pend_);
    } else if (dec_prev_ == Dir::kRight) {
      Append(acc_, pend_);
      Emit(acc_);
    } else {
      RunRecord a = acc_;
      a.last_in_row = a.last_in_frame = false;
      Emit(a);
      Emit(pend_);
    }
    has_acc_ = has_pend_ = false;
  }
}

void TransitionAbsorber::Tick(std::int64_t t, Channel<RunRecord>& in, Channel<RunRecord>& out) {
  bool pushed = false, processed = false;
  if (head_ < count_) {
    if (!out.CanPush()) {
      counters.Stall(t);
      out.NoteStall();
      return;
    }
    out.Push(pending_[static_cast<std::size_t>(head_++)]);
    pushed = true;
  }
  if (head_ == count_ && in.CanPop()) {
    Process(in.Pop());
    processed = true;
    if (!pushed && head_ < count_ && out.CanPush()) {
      out.Push(pending_[static_cast<std::size_t>(head_++)]);
      pushed = true;
    }
  }
  if (pushed || processed) counters.Busy(t);
}

}  // namespace segstereo::hdl
