// Census transforms as comparison patterns: bit k of a pixel's descriptor is
// I(p + o1_k) < I(p + o2_k). The classic census compares every window pixel
// with the centre (o2 = 0); sparse and GACT patterns (comparison pairs chosen
// by a genetic algorithm, Ahlberg et al. 2019/2020) are other pair lists.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/page_allocator.hpp"

namespace segstereo {

struct CensusPair {
  int dx1 = 0, dy1 = 0, dx2 = 0, dy2 = 0;  // offsets of the two compared pixels
  bool operator==(const CensusPair& o) const {
    return dx1 == o.dx1 && dy1 == o.dy1 && dx2 == o.dx2 && dy2 == o.dy2;
  }
};

struct CensusPattern {
  std::vector<CensusPair> pairs;  // 1 .. 64 comparisons (one 64-bit word)
  std::string name;
  int radius_x() const;  // largest |dx| over the pairs
  int radius_y() const;  // largest |dy|
  // Throws InvalidArgument if empty, longer than 64, or an offset is beyond ±15.
  void Check() const;
};

// Every pixel of a width x height window (odd sizes) against the centre.
CensusPattern DenseCensus(int width, int height);
// Every `step`-th pixel of the window (in x and y) against the centre.
CensusPattern SparseCensus(int width, int height, int step);
// "dense5x5", "dense7x7", "dense9x7", "sparse9x7". Throws InvalidArgument otherwise.
CensusPattern NamedCensus(const std::string& name);

// Grey uint16 image from an input image (uint8/uint16, 1/3/4 channels) with
// the segmenter's integer rule grey = (r + 2g + b + 2) >> 2.
Image<std::uint16_t> ToGrey16(const ImageView& image);

// Grey uint16 values of row y of an input image (the same rule) into out[0 .. width).
void GreyRow(const ImageView& image, int y, std::uint16_t* out);

// Grey rows of one view computed on demand into a ring of 2*radius+1 rows,
// for census transforms that stream down the image (rows requested in
// increasing order): memory O(width * radius) instead of a grey frame.
class GreyRowRing {
 public:
  GreyRowRing(const ImageView& view, int radius);
  // Pointers to the rows y-radius .. y+radius, clamped to the image.
  void Window(int y, std::vector<const std::uint16_t*>* out);

 private:
  const std::uint16_t* Row(int y);
  ImageView view_;
  int radius_;
  std::vector<std::vector<std::uint16_t>> rows_;
  std::vector<int> tags_;
};

// Census descriptors of one row into out[0 .. width). rows[0 .. 2*ry] are
// the grey rows y-ry .. y+ry (ry = pattern.radius_y(), already clamped to
// the image at its top and bottom); columns replicate the edge pixels.
// `scratch` is reused between calls (no allocation once warm).
void CensusRow(const std::uint16_t* const* rows, int width, const CensusPattern& pattern, std::uint64_t* out,
               std::vector<std::uint16_t>* scratch);

// The same for patterns of at most 32 comparisons, into 32-bit words (twice
// the SIMD lanes of the 64-bit version).
void CensusRow32(const std::uint16_t* const* rows, int width, const CensusPattern& pattern, std::uint32_t* out,
                 std::vector<std::uint16_t>* scratch);

// One pixel's descriptor from the window rows (as CensusRow: rows[0 .. 2*ry]
// are y-ry .. y+ry), columns clamped to [0, width).
std::uint64_t CensusPixel(const std::uint16_t* const* rows, int width, int x, const CensusPattern& pattern);

// One pixel's descriptor at a time, equal to CensusPixel, for callers that
// need the census at scattered pixels only (the plane selector's samples of
// the left view: a tenth of the pixels, where a whole row's census cost as
// much as the right view's). Dense windows at most 8 pixels wide compare a
// window row with one vector instruction; other patterns, and pixels whose
// window row would leave the image, take CensusPixel's loop.
class CensusSampler {
 public:
  explicit CensusSampler(const CensusPattern& pattern);
  // rows[0 .. 2*ry] as for CensusPixel.
  std::uint64_t Pixel(const std::uint16_t* const* rows, int width, int x) const;
  bool vectorised() const { return dense_; }  // the vector path applies (away from the borders)

 private:
  CensusPattern pattern_;
  int rx_ = 0;
  int ry_ = 0;
  bool dense_ = false;
};

// The census of a whole view (patterns of at most 32 comparisons, 32-bit
// words), computed in bands of rows that threads take one at a time (the
// plane selector's team; any thread with nothing else to do may take bands
// ahead of the stage that reads the image). The words are CensusRow32's,
// whichever thread computed which band. The view's pixels must outlive the
// object.
class CensusImage32 {
 public:
  // bands is clamped to [1, height]. Throws InvalidArgument for a view that
  // is no input image (CheckInputImage) or a pattern of more than 32
  // comparisons. pool: where the words' block comes from and goes back to
  // (page_allocator.hpp; null: a fresh mapping); it must outlive the object.
  CensusImage32(const ImageView& view, const CensusPattern& pattern, int bands, BlockPool* pool = nullptr);
  CensusImage32(const CensusImage32&) = delete;
  CensusImage32& operator=(const CensusImage32&) = delete;

  // Computes the next band no thread has taken; false once all are taken.
  // Safe to call from several threads at once.
  bool ComputeNext();
  // Computes the bands left, then waits for those other threads are still
  // computing. Afterwards complete() is true. If a band failed (in any
  // thread: its exception went to that thread's caller), throws
  // std::runtime_error instead of waiting for it.
  void Finish();
  bool complete() const { return done_.load(std::memory_order_acquire) == bands_; }
  int bands() const { return bands_; }
  int bands_done() const { return done_.load(std::memory_order_acquire); }

  const ImageView& view() const { return view_; }
  const CensusPattern& pattern() const { return pattern_; }
  // Row y at data() + y * view().width; read only once complete().
  const std::uint32_t* data() const { return words_.get(); }

 private:
  ImageView view_;
  CensusPattern pattern_;
  int bands_ = 1;
  PageArray<std::uint32_t> words_;  // mapped pages: the plane selector reads them at random
  std::atomic<int> next_{0}, done_{0};
  std::atomic<bool> failed_{false};
};

// Oracle: one pixel's descriptor, straight from the definition.
std::uint64_t CensusPixelReference(const Image<std::uint16_t>& grey, int x, int y, const CensusPattern& pattern);

}  // namespace segstereo
