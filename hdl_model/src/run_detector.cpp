#include "segstereo/hdl/run_detector.hpp"

#include "segstereo/errors.hpp"

namespace segstereo::hdl {

RunDetector::RunDetector(int channels, std::int64_t t_run, std::int64_t t_step)
    : ch_(channels), t_run_(t_run), t_step_(t_step) {
  if (channels != 1 && channels != 3) throw InvalidArgument("RunDetector: channels must be 1 or 3");
}

void RunDetector::Close(std::int32_t x1, bool last_in_row, bool last_in_frame) {
  RunRecord& r = pending_[static_cast<std::size_t>(count_++)];
  r.y = y_;
  r.x0 = x0_;
  r.x1 = x1;
  r.sum = s_;
  r.sum_sq = q_;
  r.first = first_;
  r.last = prev_;
  r.last_in_row = last_in_row;
  r.last_in_frame = last_in_frame;
  ++runs_;
}

void RunDetector::Process(const PixelBeat& beat) {
  head_ = count_ = 0;
  for (int i = 0; i < beat.count; ++i) {
    const std::int32_t x = beat.x0 + i;
    const std::uint16_t* p = beat.v.data() + i * ch_;
    bool cont = x > 0;
    if (cont)
      for (int c = 0; c < ch_; ++c) {
        const std::int64_t v = p[c];
        const std::int64_t e = v * n_ - s_[static_cast<std::size_t>(c)];
        const std::int64_t d = v - prev_[static_cast<std::size_t>(c)];
        cont = cont && e <= t_run_ * n_ && -e <= t_run_ * n_ && d <= t_step_ && -d <= t_step_;
      }
    if (!cont && x > 0) Close(x, false, false);
    if (!cont) {
      y_ = beat.y;
      x0_ = x;
      n_ = 0;
      s_.fill(0);
      q_.fill(0);
      for (int c = 0; c < ch_; ++c) first_[static_cast<std::size_t>(c)] = p[c];
    }
    ++n_;
    for (int c = 0; c < ch_; ++c) {
      const std::int64_t v = p[c];
      s_[static_cast<std::size_t>(c)] += v;
      q_[static_cast<std::size_t>(c)] += v * v;
      prev_[static_cast<std::size_t>(c)] = p[c];
    }
  }
  if (beat.last_in_row) Close(beat.x0 + beat.count, true, beat.last_in_frame);
}

void RunDetector::Tick(std::int64_t t, Channel<PixelBeat>& in, Channel<RunRecord>& out) {
  bool pushed = false;
  if (head_ < count_) {
    if (!out.CanPush()) {
      counters.Stall(t);
      out.NoteStall();
      return;
    }
    out.Push(pending_[static_cast<std::size_t>(head_++)]);
    pushed = true;
  }
  // The next beat enters the chain as soon as the port has drained the last one's runs.
  bool processed = false;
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
