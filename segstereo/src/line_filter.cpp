#include "segstereo/line_filter.hpp"

#include <algorithm>
#include <string>
#include <type_traits>

#include "grey_rgb.hpp"
#include "segstereo/errors.hpp"

namespace segstereo {

LineFilter::LineFilter(int width, int in_channels, PixelType type, bool colour, int smoothing)
    : width_(width), in_channels_(in_channels), channels_(1), radius_(smoothing), ring_rows_(2 * smoothing + 1),
      type_(type) {
  if (width <= 0) throw InvalidArgument("LineFilter: width must be at least 1, got " + std::to_string(width));
  if (in_channels != 1 && in_channels != 3 && in_channels != 4)
    throw TypeMismatch("LineFilter: " + std::to_string(in_channels) +
                       " channels is not supported; allowed: 1, 3 or 4 (alpha dropped)");
  if (type != PixelType::kU8 && type != PixelType::kU16)
    throw TypeMismatch(std::string("LineFilter: pixel type ") + PixelTypeName(type) +
                       " is not supported; allowed: uint8 or uint16");
  if (smoothing < 0 || smoothing > 2)
    throw InvalidArgument("LineFilter: smoothing must be 0, 1 or 2, got " + std::to_string(smoothing));
  channels_ = (colour && in_channels >= 3) ? 3 : 1;
  const std::size_t w = static_cast<std::size_t>(width_);
  if (radius_ > 0) {
    ring_.assign(static_cast<std::size_t>(ring_rows_) * channels_ * w, 0);
    const std::size_t padded = (w + 2 * static_cast<std::size_t>(radius_)) * channels_;
    if (type == PixelType::kU8) vsum16_.assign(padded, 0);
    else vsum_.assign(padded, 0);
  }
  out_.assign(static_cast<std::size_t>(channels_) * w, 0);
}

std::size_t LineFilter::state_bytes() const {
  return ring_.capacity() * sizeof(std::uint16_t) + vsum_.capacity() * sizeof(std::uint32_t) +
         vsum16_.capacity() * sizeof(std::uint16_t) + out_.capacity() * sizeof(std::uint16_t);
}

void LineFilter::Reset() {
  rows_in_ = 0;
  next_out_ = 0;
  out_row_ = -1;
}

bool LineFilter::Push(const std::uint8_t* row) {
  if (type_ != PixelType::kU8)
    throw TypeMismatch(std::string("LineFilter::Push: got a uint8 row, the filter was made for ") +
                       PixelTypeName(type_));
  return PushImpl(row);
}

bool LineFilter::Push(const std::uint16_t* row) {
  if (type_ != PixelType::kU16)
    throw TypeMismatch(std::string("LineFilter::Push: got a uint16 row, the filter was made for ") +
                       PixelTypeName(type_));
  return PushImpl(row);
}

template <class T>
void LineFilter::Reduce(const T* row, std::uint16_t* dst) const {
  const int w = width_;
  const int ic = in_channels_;
  if (ic == channels_) {
    // Grey, or colour from RGB: a widening copy.
    const int n = w * ic;
    for (int i = 0; i < n; ++i) dst[i] = row[i];
  } else if (channels_ == 1) {
    // Grey in integers; the weights 1-2-1 keep it exact in 2 extra bits.
    // 8-bit RGB: 16 pixels at a time first (the scalar loop's stride-3
    // loads took a tenth of a grey segmentation's instructions).
    int x0 = 0;
    if constexpr (std::is_same_v<T, std::uint8_t>) {
      if (ic == 3) x0 = detail::GreyRgb8Fast(row, w, dst);
    }
    for (int x = x0; x < w; ++x) {
      const T* p = row + static_cast<std::size_t>(x) * ic;
      dst[x] = static_cast<std::uint16_t>((static_cast<unsigned>(p[0]) + 2u * p[1] + p[2] + 2u) >> 2);
    }
  } else {
    // Colour from RGBA: drop alpha.
    for (int x = 0; x < w; ++x) {
      const T* p = row + static_cast<std::size_t>(x) * ic;
      std::uint16_t* d = dst + 3 * static_cast<std::size_t>(x);
      d[0] = p[0];
      d[1] = p[1];
      d[2] = p[2];
    }
  }
}

template <class T>
bool LineFilter::PushImpl(const T* row) {
  if (radius_ == 0) {
    Reduce(row, out_.data());
    out_row_ = rows_in_++;
    next_out_ = rows_in_;
    return true;
  }
  Reduce(row, RingRow(rows_in_));
  ++rows_in_;
  if (rows_in_ - 1 < radius_) return false;  // row y needs rows up to y + r
  Produce(next_out_++);
  return true;
}

bool LineFilter::Flush() {
  if (next_out_ >= rows_in_) return false;
  if (radius_ == 0) return false;
  Produce(next_out_++);
  return true;
}

void LineFilter::Produce(int y) {
  // Source rows y-r .. y+r, replicated at the top and (when flushing) the bottom.
  const int last = rows_in_ - 1;
  int src[5];
  for (int i = -radius_; i <= radius_; ++i) src[i + radius_] = std::clamp(y + i, 0, last);
  // 8-bit input: the largest sum is 16 * 16 * 255 = 65280, so 16-bit lanes
  // suffice (twice as many per vector register).
  const bool narrow = type_ == PixelType::kU8;
  if (radius_ == 1) {
    if (channels_ == 1) narrow ? ProduceImpl<1, 1>(src, vsum16_.data()) : ProduceImpl<1, 1>(src, vsum_.data());
    else narrow ? ProduceImpl<1, 3>(src, vsum16_.data()) : ProduceImpl<1, 3>(src, vsum_.data());
  } else {
    if (channels_ == 1) narrow ? ProduceImpl<2, 1>(src, vsum16_.data()) : ProduceImpl<2, 1>(src, vsum_.data());
    else narrow ? ProduceImpl<2, 3>(src, vsum16_.data()) : ProduceImpl<2, 3>(src, vsum_.data());
  }
  out_row_ = y;
}

// Interleaved rows: the horizontal neighbours of a value are CH values away.
// Fixed R and CH let the compiler vectorise both passes.
template <int R, int CH, class Acc>
void LineFilter::ProduceImpl(const int* src, Acc* vsum) {
  const int n = width_ * CH;
  Acc* v = vsum + R * CH;  // v[-R*CH .. n + R*CH) valid
  if constexpr (R == 1) {
    const std::uint16_t* a = RingRow(src[0]);
    const std::uint16_t* b = RingRow(src[1]);
    const std::uint16_t* d = RingRow(src[2]);
    for (int i = 0; i < n; ++i) v[i] = static_cast<Acc>(a[i] + 2u * b[i] + d[i]);
  } else {
    const std::uint16_t* a = RingRow(src[0]);
    const std::uint16_t* b = RingRow(src[1]);
    const std::uint16_t* m = RingRow(src[2]);
    const std::uint16_t* d = RingRow(src[3]);
    const std::uint16_t* e = RingRow(src[4]);
    for (int i = 0; i < n; ++i) v[i] = static_cast<Acc>(a[i] + 4u * b[i] + 6u * m[i] + 4u * d[i] + e[i]);
  }
  // Replicate the first and last pixel R times.
  for (int k = 1; k <= R; ++k)
    for (int c = 0; c < CH; ++c) {
      v[-k * CH + c] = v[c];
      v[n - CH + k * CH + c] = v[n - CH + c];
    }
  std::uint16_t* o = out_.data();
  // Acc arithmetic wraps harmlessly for uint16: every sum fits (see Produce).
  if constexpr (R == 1) {
    for (int i = 0; i < n; ++i)
      o[i] = static_cast<std::uint16_t>(static_cast<Acc>(v[i - CH] + 2 * v[i] + v[i + CH] + 8u) >> 4);
  } else {
    for (int i = 0; i < n; ++i)
      o[i] = static_cast<std::uint16_t>(
          static_cast<Acc>(v[i - 2 * CH] + 4 * v[i - CH] + 6 * v[i] + 4 * v[i + CH] + v[i + 2 * CH] + 128u) >> 8);
  }
}

}  // namespace segstereo
