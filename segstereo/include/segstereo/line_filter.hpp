// The segmenter's front end: channel reduction and separable binomial
// smoothing, streaming one row in, at most one row out.
//
// Exact integer rules (the hardware model mirrors them):
//   grey  g = (r + 2g + b + 2) >> 2 of the input samples (RGB order; alpha dropped);
//         a 1-channel input is used as it is;
//   colour: the first 3 channels as they are.
//   smoothing radius r (0, 1, 2) with weights w = [1 2 1] or [1 4 6 4 1]:
//   out(x, y) = (sum_{i,j} w_i w_j in(clamp(x + j - r), clamp(y + i - r)) + 2^(4r-1)) >> 4r
//   (one rounding; clamp = replicate the border; vertical sums first, then
//   horizontal, which is exact because nothing is rounded in between).
// Output row y is produced when input row y + r arrives (or at Flush()).
// The ring holds 2r + 1 reduced input rows (2r line buffers plus the row
// being written).
#pragma once

#include <cstdint>
#include <vector>

#include "segstereo/image.hpp"

namespace segstereo {

class LineFilter {
 public:
  // width >= 1; in_channels 1, 3 or 4; type kU8 or kU16; colour: keep 3
  // channels of a >= 3-channel input (otherwise grey); smoothing 0..2.
  LineFilter(int width, int in_channels, PixelType type, bool colour, int smoothing);

  // Feeds the next input row (width * in_channels samples of the
  // constructor's type; TypeMismatch otherwise). Returns true when a work row
  // became ready: read it with Row()/row_index() before the next call.
  bool Push(const std::uint8_t* row);
  bool Push(const std::uint16_t* row);
  // After the last input row: produces the next delayed row; false when none is left.
  bool Flush();
  // Forgets the frame.
  void Reset();

  // The ready work row: width() pixels of channels() interleaved values.
  const std::uint16_t* Row() const { return out_.data(); }
  int row_index() const { return out_row_; }  // input row the ready work row belongs to

  int width() const { return width_; }
  int in_channels() const { return in_channels_; }
  int channels() const { return channels_; }  // work channels: 1 or 3
  int radius() const { return radius_; }
  PixelType type() const { return type_; }
  int rows_in() const { return rows_in_; }
  std::size_t state_bytes() const;

 private:
  template <class T>
  bool PushImpl(const T* row);
  template <class T>
  void Reduce(const T* row, std::uint16_t* dst) const;
  void Produce(int y);  // computes work row y from the ring into out_
  template <int R, int CH, class Acc>
  void ProduceImpl(const int* src, Acc* vsum);
  std::uint16_t* RingRow(int input_row) {
    const int slot = input_row % ring_rows_;
    return ring_.data() + static_cast<std::size_t>(slot) * channels_ * width_;
  }

  int width_, in_channels_, channels_, radius_, ring_rows_;
  PixelType type_;
  int rows_in_ = 0;   // input rows pushed
  int next_out_ = 0;  // next work row to produce
  int out_row_ = -1;
  std::vector<std::uint16_t> ring_;   // ring_rows_ rows of width_ x channels_ values
  std::vector<std::uint32_t> vsum_;   // vertical sums, padded by radius_ pixels on both sides
  std::vector<std::uint16_t> vsum16_; // the same for 8-bit input, where every sum fits 16 bits
  std::vector<std::uint16_t> out_;    // width_ x channels_ values
};

}  // namespace segstereo
