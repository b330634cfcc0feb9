#include "segstereo/hdl/pixel_source.hpp"

#include <algorithm>
#include <string>

namespace segstereo::hdl {

PixelSource::PixelSource(const ImageView& image, int ppc, std::int64_t line_cycles)
    : image_(image), ppc_(ppc), line_cycles_(line_cycles) {
  CheckInputImage(image, "PixelSource: image");
  if (image.type != PixelType::kU8 && image.type != PixelType::kU16)
    throw TypeMismatch(std::string("PixelSource: pixel type ") + PixelTypeName(image.type) +
                       " is not supported; allowed: uint8 or uint16");
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw TypeMismatch("PixelSource: " + std::to_string(image.channels) + " channels; allowed: 1, 3 or 4");
  if (ppc < 1 || ppc > kMaxPpc) throw InvalidArgument("PixelSource: ppc must be in 1..8");
  beats_per_row_ = (image.width + ppc - 1) / ppc;
  if (line_cycles < beats_per_row_)
    throw InvalidArgument("PixelSource: line_cycles must be >= ceil(width / ppc)");
  channels_ = image.channels == 1 ? 1 : 3;
  total_beats_ = static_cast<std::int64_t>(beats_per_row_) * image.height;
}

std::int64_t PixelSource::NextDue() const {
  if (done()) return kNever;
  const std::int64_t y = next_ / beats_per_row_, b = next_ % beats_per_row_;
  return y * line_cycles_ + b;
}

PixelBeat PixelSource::MakeBeat(std::int64_t k) const {
  PixelBeat beat;
  beat.y = static_cast<std::int32_t>(k / beats_per_row_);
  beat.beat = static_cast<std::int32_t>(k % beats_per_row_);
  beat.x0 = beat.beat * ppc_;
  beat.count = std::min(ppc_, image_.width - beat.x0);
  beat.last_in_row = beat.beat == beats_per_row_ - 1;
  beat.last_in_frame = beat.last_in_row && beat.y == image_.height - 1;
  const int ic = image_.channels;
  for (int i = 0; i < beat.count; ++i) {
    const std::size_t src = static_cast<std::size_t>(beat.x0 + i) * static_cast<std::size_t>(ic);
    for (int c = 0; c < channels_; ++c) {
      const std::uint16_t v = image_.type == PixelType::kU8 ? image_.row<std::uint8_t>(beat.y)[src + c]
                                                            : image_.row<std::uint16_t>(beat.y)[src + c];
      beat.v[static_cast<std::size_t>(i * channels_ + c)] = v;
    }
  }
  return beat;
}

void PixelSource::Tick(std::int64_t t, Channel<PixelBeat>& out) {
  if (done() || t < NextDue()) return;
  if (!out.CanPush()) {
    counters.Stall(t);  // overflow: a real sensor would lose these pixels
    out.NoteStall();
    return;
  }
  out.Push(MakeBeat(next_));
  if (first_beat_ < 0) first_beat_ = t;
  last_beat_ = t;
  ++next_;
  counters.Busy(t);
}

}  // namespace segstereo::hdl
