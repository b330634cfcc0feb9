// Image resampling (OpenCV's cv::resize) in segstereo's conventions: used to
// make larger test pairs from real ones (benchmarks) and smaller pictures for
// reports. Upscaling by pixel repetition would make blocky images whose
// segment statistics are nothing like a real high-resolution sensor's.
#pragma once

#include <cstdint>
#include <string>

#include "segstereo/errors.hpp"
#include "segstereo/image.hpp"

namespace segstereo {

enum class Interpolation : std::uint8_t {
  kNearest,  // the nearest sample, pixel centres aligned (cv::INTER_NEAREST_EXACT); use for labels, masks, gt
  kLinear,   // bilinear (cv::INTER_LINEAR)
  kCubic,    // bicubic (cv::INTER_CUBIC); integer results are rounded and saturated
  kArea,     // pixel-area average (cv::INTER_AREA): the right choice for downscaling pictures
};

// "nearest", "linear", "cubic" or "area" -> Interpolation; InvalidArgument otherwise.
Interpolation ParseInterpolation(const std::string& name);
// The inverse of ParseInterpolation.
const char* InterpolationName(Interpolation interpolation);

// A resized image: one of the members holds the pixels, as `type` says.
struct ResizedImage {
  PixelType type = PixelType::kU8;  // kU8, kU16 or kF32
  Image<std::uint8_t> u8;
  Image<std::uint16_t> u16;
  Image<float> f32;

  ImageView view() const;
};

// Resamples `image` (uint8, uint16 or float32; 1, 3 or 4 channels, kept as
// they are; any row stride) to width x height pixels (each >= 1, no upper
// cap). Pixel centres are aligned: source x = (x_out + 0.5) * w_in / w_out - 0.5
// for every interpolation, so disparities of a resized pair scale by exactly
// w_out / w_in. float32 input: any output sample whose interpolation support
// includes a non-finite input sample is +inf (segstereo's invalid marker;
// cv::resize itself would give NaN or -inf there), so invalid disparities stay
// invalid and never leak as numbers. Throws TypeMismatch for another pixel
// type or channel count, InvalidArgument for an empty image or a size < 1.
ResizedImage Resize(const ImageView& image, int width, int height, Interpolation interpolation);

}  // namespace segstereo
