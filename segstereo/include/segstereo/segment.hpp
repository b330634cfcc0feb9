// The segment descriptor: what the line-wise segmenter emits for each closed
// segment, and all the correspondence stage sees of the image.
//
// Coordinates: x to the right, y down, pixel centres at integers. A run
// [x0, x1) covers pixels x0 .. x1-1 of one row.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace segstereo {

// One horizontal run of a segment in one row.
struct Span {
  std::int32_t y = 0;   // row
  std::int32_t x0 = 0;  // first pixel
  std::int32_t x1 = 0;  // one past the last pixel
};

// Left and right boundary of a segment in one sampled row. Sub-pixel edges
// are where the intensity crosses half-way between the two runs that meet
// there (or the pixel edge x0 - 0.5 / x1 - 0.5 at the image border).
struct EdgeSample {
  std::int32_t y = 0;         // row (a multiple of the segment's sample_stride)
  std::int32_t x_left = 0;    // leftmost pixel of the segment in this row
  std::int32_t x_right = 0;   // rightmost pixel of the segment in this row (inclusive)
  float left = 0.f;           // sub-pixel left boundary (about x_left - 0.5)
  float right = 0.f;          // sub-pixel right boundary (about x_right + 0.5)
};

constexpr int kMaxChannels = 3;  // colour segments use 3 channels; grey uses channel 0

struct Segment {
  std::int32_t id = 0;        // 0, 1, 2, ... in emission (closing) order within a frame
  std::int32_t y0 = 0;        // first row
  std::int32_t y1 = 0;        // last row (inclusive)
  std::int32_t x_min = 0;     // bounding box, inclusive
  std::int32_t x_max = 0;
  std::int64_t area = 0;      // pixels
  std::int32_t channels = 1;  // 1 (grey) or 3 (colour)
  // Per-channel sums over the segment's pixels (after the segmenter's optional
  // smoothing), in input units; integers so that every implementation
  // (C++, hardware model, Verilog) agrees bit for bit.
  std::array<std::int64_t, kMaxChannels> sum{};
  std::array<std::int64_t, kMaxChannels> sum_sq{};
  std::int64_t sum_x = 0;     // sum of pixel x (centroid = sum_x / area)
  std::int64_t sum_y = 0;     // sum of pixel y
  std::int32_t run_count = 0; // number of runs (spans)
  bool small = false;         // area < SegmenterOptions::min_segment_area

  // Boundary samples at rows y with y % sample_stride == 0 inside [y0, y1]
  // (sample_stride a power of two, grown so that at most 2*K samples are
  // kept, K = SegmenterOptions::edge_samples). Sorted by y. Rows that are
  // multiples of a larger stride are present in every segment with a smaller
  // stride that covers them, so two segments can be compared row by row.
  // K = 0 keeps no samples: sample_stride 0, edges empty.
  std::int32_t sample_stride = 1;
  std::vector<EdgeSample> edges;

  // Ids of adjacent segments (sharing a pixel edge under the segmenter's
  // connectivity) that closed *before* this one. Adjacency is reported once,
  // by the later-closing segment; the segment graph symmetrises it.
  std::vector<std::int32_t> earlier_neighbours;

  // All runs of the segment, sorted by (y, x0); filled only when
  // SegmenterOptions::keep_spans is set (the painter needs them).
  std::vector<Span> spans;

  double mean(int c) const { return area ? static_cast<double>(sum[c]) / static_cast<double>(area) : 0.0; }
  double variance(int c) const {
    if (!area) return 0.0;
    const double m = mean(c);
    return static_cast<double>(sum_sq[c]) / static_cast<double>(area) - m * m;
  }
  double cx() const { return area ? static_cast<double>(sum_x) / static_cast<double>(area) : 0.0; }
  double cy() const { return area ? static_cast<double>(sum_y) / static_cast<double>(area) : 0.0; }
  int height() const { return y1 - y0 + 1; }
  int width() const { return x_max - x_min + 1; }
};

// A Segment's fields without its vectors (edge samples, neighbours, spans):
// what a view segmented as a stream keeps of each segment for the grouping.
// No heap blocks, about half a Segment's size, and trivially copyable, so
// a growing vector of them moves by memcpy.
struct SegmentDescriptor {
  std::int32_t id = 0;
  std::int32_t y0 = 0;
  std::int32_t y1 = 0;
  std::int32_t x_min = 0;
  std::int32_t x_max = 0;
  std::int64_t area = 0;
  std::int32_t channels = 1;
  std::array<std::int64_t, kMaxChannels> sum{};
  std::array<std::int64_t, kMaxChannels> sum_sq{};
  std::int64_t sum_x = 0;
  std::int64_t sum_y = 0;
  std::int32_t run_count = 0;
  bool small = false;
};
inline SegmentDescriptor DescriptorOf(const Segment& s) {
  return SegmentDescriptor{s.id, s.y0, s.y1, s.x_min, s.x_max, s.area, s.channels, s.sum, s.sum_sq,
                           s.sum_x, s.sum_y, s.run_count, s.small};
}

}  // namespace segstereo
