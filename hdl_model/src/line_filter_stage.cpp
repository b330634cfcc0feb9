#include "segstereo/hdl/line_filter_stage.hpp"

#include <algorithm>

#include "segstereo/errors.hpp"

namespace segstereo::hdl {

LineFilterStage::LineFilterStage(int width, int height, int in_channels, bool colour, int smoothing, int ppc)
    : width_(width), height_(height), in_ch_(in_channels), r_(smoothing), ppc_(ppc), colour_(colour) {
  if (width < 1 || height < 1) throw InvalidArgument("LineFilterStage: width and height must be >= 1");
  if (in_channels != 1 && in_channels != 3) throw InvalidArgument("LineFilterStage: in_channels must be 1 or 3");
  if (smoothing < 0 || smoothing > 2) throw InvalidArgument("LineFilterStage: smoothing must be 0, 1 or 2");
  if (ppc < 1 || ppc > kMaxPpc) throw InvalidArgument("LineFilterStage: ppc must be in 1..8");
  wch_ = in_channels == 3 && colour ? 3 : 1;
  beats_ = (width + ppc - 1) / ppc;
  h_ = (r_ + ppc - 1) / ppc;
  static const std::uint32_t w1[3] = {1, 2, 1}, w2[5] = {1, 4, 6, 4, 1};
  for (int i = 0; i <= 2 * r_; ++i) weights_[i] = r_ == 1 ? w1[i] : (r_ == 2 ? w2[i] : 1);
  shift_ = 4 * r_;
  if (r_ > 0) {
    ring_.assign(static_cast<std::size_t>(2 * r_ + 1) * static_cast<std::size_t>(width) * static_cast<std::size_t>(wch_), 0);
    vsum_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(wch_), 0);
  }
}

void LineFilterStage::VerticalSums(int yo, int x_begin, int x_end) {
  const std::size_t row_len = static_cast<std::size_t>(width_) * static_cast<std::size_t>(wch_);
  for (int i = 0; i <= 2 * r_; ++i) {
    const int ys = std::clamp(yo + i - r_, 0, height_ - 1);
    const std::uint16_t* src = ring_.data() + static_cast<std::size_t>(ys % (2 * r_ + 1)) * row_len;
    const std::uint32_t w = weights_[i];
    for (std::size_t k = static_cast<std::size_t>(x_begin) * static_cast<std::size_t>(wch_);
         k < static_cast<std::size_t>(x_end) * static_cast<std::size_t>(wch_); ++k) {
      if (i == 0) vsum_[k] = 0;
      vsum_[k] += w * src[k];
    }
  }
}

void LineFilterStage::Absorb(const PixelBeat& beat) {
  if (r_ == 0) return;
  const std::size_t row_len = static_cast<std::size_t>(width_) * static_cast<std::size_t>(wch_);
  std::uint16_t* dst = ring_.data() + static_cast<std::size_t>(beat.y % (2 * r_ + 1)) * row_len;
  for (int i = 0; i < beat.count; ++i) {
    const std::uint16_t* p = beat.v.data() + i * in_ch_;
    std::uint16_t* d = dst + static_cast<std::size_t>(beat.x0 + i) * static_cast<std::size_t>(wch_);
    if (in_ch_ == 1) d[0] = p[0];
    else if (wch_ == 1) d[0] = static_cast<std::uint16_t>((p[0] + 2u * p[1] + p[2] + 2u) >> 2);
    else for (int c = 0; c < 3; ++c) d[c] = p[c];
  }
  if (beat.y >= r_) VerticalSums(beat.y - r_, beat.x0, beat.x0 + beat.count);
}

PixelBeat LineFilterStage::Produce(int yo, int b) const {
  PixelBeat out;
  out.y = yo;
  out.beat = b;
  out.x0 = b * ppc_;
  out.count = std::min(ppc_, width_ - out.x0);
  out.last_in_row = b == beats_ - 1;
  out.last_in_frame = out.last_in_row && yo == height_ - 1;
  const std::uint32_t round = shift_ > 0 ? 1u << (shift_ - 1) : 0u;
  for (int i = 0; i < out.count; ++i) {
    const int x = out.x0 + i;
    for (int c = 0; c < wch_; ++c) {
      std::uint32_t acc = 0;
      for (int j = 0; j <= 2 * r_; ++j) {
        const int xs = std::clamp(x + j - r_, 0, width_ - 1);
        acc += weights_[j] * vsum_[static_cast<std::size_t>(xs) * static_cast<std::size_t>(wch_) + static_cast<std::size_t>(c)];
      }
      out.v[static_cast<std::size_t>(i * wch_ + c)] = static_cast<std::uint16_t>((acc + round) >> shift_);
    }
  }
  return out;
}

void LineFilterStage::StartFlushIfNeeded() {
  if (!input_done_ || owed_row_ >= 0 || next_out_row_ >= height_) return;
  // A row the input never completes (its lower neighbours are beyond the
  // frame): vertical sums from the line buffers with the border replicated.
  owed_row_ = next_out_row_;
  owed_next_ = 0;
  VerticalSums(owed_row_, 0, width_);
}

void LineFilterStage::Tick(std::int64_t t, Channel<PixelBeat>& in, Channel<PixelBeat>& out) {
  if (owed_row_ >= 0) {  // tail of a row or a flush row: one beat per clock, input waits
    if (!out.CanPush()) {
      counters.Stall(t);
      out.NoteStall();
      return;
    }
    out.Push(Produce(owed_row_, owed_next_++));
    counters.Busy(t);
    if (owed_next_ == beats_) {
      next_out_row_ = owed_row_ + 1;
      owed_row_ = -1;
      StartFlushIfNeeded();
    }
    return;
  }
  if (!in.CanPop()) return;
  const PixelBeat& beat = in.Front();
  if (r_ == 0) {
    if (!out.CanPush()) {
      counters.Stall(t);
      out.NoteStall();
      return;
    }
    PixelBeat o = in.Pop();
    if (in_ch_ == 3 && wch_ == 1)
      for (int i = 0; i < o.count; ++i) {
        const std::uint16_t* p = o.v.data() + 3 * i;
        o.v[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>((p[0] + 2u * p[1] + p[2] + 2u) >> 2);
      }
    if (o.last_in_row) next_out_row_ = o.y + 1;
    out.Push(o);
    counters.Busy(t);
    return;
  }
  const bool produces = beat.y >= r_ && beat.beat >= h_;
  if (produces && !out.CanPush()) {
    counters.Stall(t);
    out.NoteStall();
    return;
  }
  const PixelBeat b = in.Pop();
  Absorb(b);
  counters.Busy(t);
  if (produces) out.Push(Produce(b.y - r_, b.beat - h_));
  if (b.last_in_row) {
    if (b.y >= r_) {
      owed_row_ = b.y - r_;  // the right border: the row's last min(h, beats) beats
      owed_next_ = std::max(0, beats_ - h_);
    }
    if (b.last_in_frame) {
      input_done_ = true;
      StartFlushIfNeeded();
    }
  }
}

}  // namespace segstereo::hdl
