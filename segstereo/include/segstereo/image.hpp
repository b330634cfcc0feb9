// Image containers shared by every stage.
//
// ImageView: a non-owning, read-only view with interleaved channels and any row
// stride in bytes (negative strides too, e.g. a vertically flipped numpy view).
// Image<T>: an owning, contiguous, interleaved image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "segstereo/errors.hpp"
#include "segstereo/page_allocator.hpp"

namespace segstereo {

enum class PixelType : std::uint8_t { kU8, kU16, kI32, kF32 };

// Bytes per sample of a pixel type.
std::size_t BytesPerSample(PixelType type);
// "uint8", "uint16", "int32", "float32".
const char* PixelTypeName(PixelType type);

template <class T>
constexpr PixelType PixelTypeOf() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return PixelType::kU8;
  else if constexpr (std::is_same_v<T, std::uint16_t>) return PixelType::kU16;
  else if constexpr (std::is_same_v<T, std::int32_t>) return PixelType::kI32;
  else {
    static_assert(std::is_same_v<T, float>, "Image<T>: T must be uint8_t, uint16_t, int32_t or float");
    return PixelType::kF32;
  }
}

struct ImageView {
  const std::uint8_t* data = nullptr;  // first byte of row 0
  int width = 0;                       // pixels per row
  int height = 0;                      // rows
  int channels = 1;                    // interleaved samples per pixel
  PixelType type = PixelType::kU8;     // sample type
  std::ptrdiff_t stride = 0;           // bytes from the start of row y to row y+1

  ImageView() = default;
  ImageView(const void* data_, int width_, int height_, int channels_, PixelType type_,
            std::ptrdiff_t stride_bytes)
      : data(static_cast<const std::uint8_t*>(data_)), width(width_), height(height_),
        channels(channels_), type(type_), stride(stride_bytes) {}

  bool empty() const { return width <= 0 || height <= 0 || data == nullptr; }
  std::size_t pixel_count() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  // Typed pointer to the first sample of row y. T must match `type`
  // (checked by callers through RequireType()).
  template <class T>
  const T* row(int y) const {
    return reinterpret_cast<const T*>(data + static_cast<std::ptrdiff_t>(y) * stride);
  }
  // A view of rows [y0, y0 + rows).
  ImageView rows(int y0, int rows_) const {
    ImageView v = *this;
    v.data = data + static_cast<std::ptrdiff_t>(y0) * stride;
    v.height = rows_;
    return v;
  }
  std::string Describe() const;  // e.g. "640x480x3 uint8"
};

// Throws InvalidArgument if the view is empty or its stride cannot hold a row,
// TypeMismatch if its type or channel count is not allowed for an input image
// (uint8 or uint16; 1, 3 or 4 channels). `what` names the argument in messages.
void CheckInputImage(const ImageView& view, const char* what);
// Throws InvalidArgument unless a and b have the same width, height, channels and type.
void CheckSameShape(const ImageView& a, const ImageView& b, const char* what_a, const char* what_b);

template <class T>
class Image;
// A float32 input image, every sample finite and in [0, 1] (the float
// convention of scikit-image, PyTorch and OpenCV's convertTo(CV_32F, 1 / 255.)),
// as a contiguous uint16 image at full scale, round(v * 65535): the stages
// take 8- or 16-bit samples, and 16 bits keep more than an 8-bit source had
// (v = u / 255 gives exactly u * 257). InvalidArgument names the first
// sample (x, y, channel) that is NaN, infinite or outside [0, 1], and for
// values up to 255 says to divide by 255; the view's shape is checked as by
// CheckInputImage, and a type other than float32 is a TypeMismatch.
Image<std::uint16_t> FloatToU16(const ImageView& view, const char* what);

template <class T>
class Image {
 public:
  using value_type = T;
  // Large images are mapped pages (page_allocator.hpp).
  using Storage = std::vector<T, PageAllocator<T>>;

  Image() = default;
  Image(int width, int height, int channels = 1, T fill = T()) { Reset(width, height, channels, fill); }
  // An empty image whose storage will come from `alloc` (e.g. a matcher's
  // BlockPool); Reset keeps it.
  explicit Image(const PageAllocator<T>& alloc) : data_(alloc) {}

  void Reset(int width, int height, int channels = 1, T fill = T()) {
    if (width < 0 || height < 0 || channels <= 0)
      throw InvalidArgument("Image: size must be non-negative and channels positive, got " +
                            std::to_string(width) + "x" + std::to_string(height) + "x" +
                            std::to_string(channels));
    width_ = width;
    height_ = height;
    channels_ = channels;
    data_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                     static_cast<std::size_t>(channels),
                 fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  bool empty() const { return data_.empty(); }
  std::size_t size() const { return data_.size(); }  // samples
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  T* row(int y) { return data_.data() + RowOffset(y); }
  const T* row(int y) const { return data_.data() + RowOffset(y); }
  T& at(int x, int y, int c = 0) { return data_[RowOffset(y) + static_cast<std::size_t>(x) * channels_ + c]; }
  const T& at(int x, int y, int c = 0) const {
    return data_[RowOffset(y) + static_cast<std::size_t>(x) * channels_ + c];
  }
  std::ptrdiff_t stride_bytes() const {
    return static_cast<std::ptrdiff_t>(width_) * channels_ * static_cast<std::ptrdiff_t>(sizeof(T));
  }
  ImageView view() const {
    return ImageView(data_.data(), width_, height_, channels_, PixelTypeOf<T>(), stride_bytes());
  }
  // Hands the samples over (e.g. to a numpy array) and leaves the image empty.
  Storage Release() {
    width_ = height_ = 0;
    channels_ = 1;
    return std::move(data_);
  }
  bool operator==(const Image& o) const {
    return width_ == o.width_ && height_ == o.height_ && channels_ == o.channels_ && data_ == o.data_;
  }

 private:
  std::size_t RowOffset(int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) * static_cast<std::size_t>(channels_);
  }
  int width_ = 0;
  int height_ = 0;
  int channels_ = 1;
  Storage data_;
};

// Deep copy of any view into a contiguous image of the same type (T must match).
template <class T>
Image<T> CopyToImage(const ImageView& view);

using DisparityImage = Image<float>;   // float32, +inf invalid
using LabelImage = Image<std::int32_t>;

}  // namespace segstereo
