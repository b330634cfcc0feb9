// Stage 1: the incremental line-wise segmenter.
//
// Rows stream in one at a time (optionally smoothed by a LineFilter), are cut
// into runs of similar intensity, linked to the runs of the previous row, and
// every segment that no run of the current row continues is closed and emitted
// at once with its descriptor (segment.hpp). Memory is O(width + live
// segments): nothing holds the frame. The exact rules (integer-exact, so that
// the hardware model and the Verilog agree bit for bit) are in docs/SEGMENTER.md;
// segmenter_reference.hpp writes the same rules for clarity over a whole image.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/segment.hpp"

namespace segstereo {

struct SegmenterOptions {
  // Use the 3 colour channels of an RGB(A) input (true) or reduce every pixel
  // to grey = (r + 2g + b + 2) >> 2 first (false). A grey input is always
  // segmented as grey. Colour halves the segments that leak across depth
  // edges on Middlebury (docs/SEGMENTER.md) and costs 2-3x the time of grey.
  bool colour = true;
  // Separable binomial smoothing before segmentation, integer with one
  // rounding, replicated border: 0 = none, 1 = [1 2 1]/4 (x) [1 2 1]/4,
  // 2 = [1 4 6 4 1]/16 (x) the same. Costs 2*smoothing line buffers and
  // delays the output by `smoothing` rows (coordinates stay the input's).
  int smoothing = 1;
  // T_run: a pixel continues the current run only while it is within T_run of
  // the run's running mean (every channel). 8-bit intensity units, 0..255;
  // scaled to the input range by input_max.
  int run_threshold = 12;
  // T_step: ... and within T_step of the previous pixel (every channel): a run
  // breaks at a strong gradient even if the mean is still close. 0..255,
  // 8-bit units.
  int step_threshold = 16;
  // T_link: a run joins an overlapping run of the previous row when their
  // means differ by at most T_link (every channel). 0..255, 8-bit units.
  // The main knob against leaking across weak edges (chains of links).
  int link_threshold = 4;
  // Transition pixels: a single-pixel run whose value lies between its two
  // neighbouring pixels (every channel) joins the run of the closer one, so
  // blurred edges do not leave one-pixel segments behind (docs/SEGMENTER.md).
  bool absorb_transitions = true;
  // Pixel connectivity between rows: 4 (runs must share a column) or 8
  // (diagonal contact is enough).
  int connectivity = 4;
  // K: each segment keeps boundary samples at between K and 2K rows
  // (every row when it is at most 2K rows high). 2 .. 1<<20, or 0: no
  // samples at all (Segment::edges empty, sample_stride 0; saves the time of
  // the sub-pixel edges when nothing reads them).
  int edge_samples = 8;
  // Segments with area (pixels) below this are still emitted, with
  // Segment::small = true. >= 0; 0 marks none.
  std::int64_t min_segment_area = 16;
  // Fill Segment::earlier_neighbours (the adjacency graph). About a fifth of
  // the time on textured images; off leaves the lists empty.
  bool neighbours = true;
  // Fill Segment::spans (all runs of the segment). Costs memory proportional
  // to the number of runs of the live segments.
  bool keep_spans = false;
  // Accumulate per-channel sums of squares (Segment::sum_sq, variance()).
  // Off: every sum_sq is 0 and variance() is meaningless; the run detector
  // then stores half as much per pixel (the matcher turns it off: nothing
  // in it reads the squares).
  bool second_moments = true;
  // The input value that corresponds to 255 in the 8-bit threshold units
  // (thresholds are scaled by round(T * input_max / 255)). 0 = the type's
  // maximum (255 for uint8, 65535 for uint16); e.g. 4095 for 12-bit data in
  // uint16. 0 .. 65535, at most the pixel type's maximum.
  int input_max = 0;

  // Throws InvalidArgument naming the first field that is out of range.
  void Check() const;
};

// Counters of one frame (reset by Reset()). Live labels are the segmenter's
// whole state besides two run tables of at most `width` runs each: the
// memory bound is peak_live_segments <= 2 * width (a live segment has a run
// in the previous or the current row, and merged labels are freed at the end
// of the row that merged them).
struct SegmenterStats {
  std::int64_t rows = 0;              // rows segmented (after the smoothing delay)
  std::int64_t runs = 0;              // runs found
  std::int64_t segments = 0;          // segments emitted
  std::int64_t merges = 0;            // label merges (a run bridging two segments)
  std::int32_t peak_runs_per_row = 0;
  std::int32_t peak_live_segments = 0;  // label slots in use at once (incl. merged, until freed)
  std::int32_t label_table_size = 0;    // label slots ever allocated (== peak: slots are recycled)
  std::int64_t peak_adjacency_entries = 0;  // largest adjacency list of a live segment
  std::size_t state_bytes = 0;        // bytes reserved by the segmenter's tables (approximate)
};

// Called with each segment as soon as it closes, in emission (id) order.
using SegmentCallback = std::function<void(Segment&&)>;

// The streaming segmenter. Usage:
//   LineSegmenter seg(width, channels, PixelType::kU8, options);
//   seg.SetCallback([](Segment&& s) { ... });     // or pull with TakeSegments()
//   for (each row) seg.PushRow(row_pointer);
//   seg.Finish();                                 // closes the remaining segments
//   seg.Reset();                                  // ready for the next frame
// Without a callback, emitted segments queue inside and TakeSegments() moves
// them out (any time). Segments are emitted during PushRow/Finish, so a
// callback runs on the caller's thread; if it throws, the exception leaves
// PushRow and the frame must be Reset().
class LineSegmenter {
 public:
  // width >= 1 pixels (at most 1<<23, so that the int64 link test cannot
  // overflow), channels 1/3/4 interleaved (alpha dropped), type kU8 or kU16.
  // height > 0 declares the frame height (more rows, or Finish() with fewer,
  // then throw); 0 = unknown.
  LineSegmenter(int width, int channels, PixelType type, const SegmenterOptions& options, int height = 0);
  ~LineSegmenter();
  LineSegmenter(LineSegmenter&&) noexcept;
  LineSegmenter& operator=(LineSegmenter&&) noexcept;
  LineSegmenter(const LineSegmenter&) = delete;
  LineSegmenter& operator=(const LineSegmenter&) = delete;

  void SetCallback(SegmentCallback callback);

  // One row of width*channels samples. The type must match the constructor's
  // (TypeMismatch otherwise).
  void PushRow(const std::uint8_t* row);
  void PushRow(const std::uint16_t* row);
  // Every row of `rows` (any height >= 1, any stride); width, channels and
  // type must match the constructor's.
  void PushRows(const ImageView& rows);
  // End of frame: segments the rows still held back by the smoothing delay
  // and closes every live segment. Rows after Finish() throw until Reset().
  void Finish();
  // Forgets the frame, including emitted segments not yet taken (keeps the
  // buffers): ready for the next one.
  void Reset();

  // Emitted segments not delivered to a callback, in id order; empties the queue.
  std::vector<Segment> TakeSegments();

  int width() const;
  int channels() const;          // input channels
  int segment_channels() const;  // 1 (grey) or 3 (colour)
  PixelType type() const;
  int rows_pushed() const;       // input rows pushed in this frame
  int delay() const;             // rows of smoothing delay (== options.smoothing)
  bool finished() const;
  const SegmenterOptions& options() const;
  const SegmenterStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct Segmentation {
  int width = 0;
  int height = 0;
  int channels = 1;               // segment channels: 1 (grey) or 3 (colour)
  std::vector<Segment> segments;  // segments[i].id == i
  LabelImage labels;              // height x width segment ids; empty unless asked for
  SegmenterStats stats;
};

// Whole-image convenience: pushes every row of `image` through a LineSegmenter.
// with_labels also paints the int32 label image (value = segment id), which
// needs the spans; they are returned only if options.keep_spans is set.
Segmentation SegmentImage(const ImageView& image, const SegmenterOptions& options, bool with_labels = false);

// Paints segments' spans into a width x height label image (value = id).
// Throws InvalidArgument if a segment has area but no spans, or a span is
// outside the image; pixels no span covers are -1.
LabelImage PaintLabels(const std::vector<Segment>& segments, int width, int height);

}  // namespace segstereo
