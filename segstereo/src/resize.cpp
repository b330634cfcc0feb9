#include "segstereo/resize.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace segstereo {

namespace {

int CvInterpolation(Interpolation i) {
  switch (i) {
    // INTER_NEAREST (the default nearest) picks floor(x_out * scale), half a
    // pixel off the centre-aligned geometry of the other modes; _EXACT is aligned.
    case Interpolation::kNearest: return cv::INTER_NEAREST_EXACT;
    case Interpolation::kLinear: return cv::INTER_LINEAR;
    case Interpolation::kCubic: return cv::INTER_CUBIC;
    case Interpolation::kArea: return cv::INTER_AREA;
  }
  throw InvalidArgument("Resize: unknown interpolation");
}

int CvDepth(PixelType t) {
  switch (t) {
    case PixelType::kU8: return CV_8U;
    case PixelType::kU16: return CV_16U;
    case PixelType::kF32: return CV_32F;
    default: break;
  }
  throw TypeMismatch(std::string("resize: image: pixel type ") + PixelTypeName(t) +
                     " is not supported; allowed: uint8, uint16, float32");
}

// A cv::Mat over the view's memory when its rows are laid out as OpenCV needs
// (positive stride, at least one row apart), else a contiguous copy.
cv::Mat WrapOrCopy(const ImageView& v, int cv_type) {
  const std::size_t row_bytes = static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.channels) *
                                BytesPerSample(v.type);
  if (v.stride > 0 && static_cast<std::size_t>(v.stride) >= row_bytes &&
      static_cast<std::size_t>(v.stride) % BytesPerSample(v.type) == 0)
    return cv::Mat(v.height, v.width, cv_type, const_cast<std::uint8_t*>(v.data), static_cast<std::size_t>(v.stride));
  cv::Mat copy(v.height, v.width, cv_type);
  for (int y = 0; y < v.height; ++y) std::memcpy(copy.ptr(y), v.row<std::uint8_t>(y), row_bytes);
  return copy;
}

template <class T>
Image<T> FromMat(const cv::Mat& m, int channels) {
  Image<T> out(m.cols, m.rows, channels);
  const std::size_t row_bytes = static_cast<std::size_t>(m.cols) * static_cast<std::size_t>(channels) * sizeof(T);
  for (int y = 0; y < m.rows; ++y) std::memcpy(out.row(y), m.ptr(y), row_bytes);
  return out;
}

}  // namespace

Interpolation ParseInterpolation(const std::string& name) {
  if (name == "nearest") return Interpolation::kNearest;
  if (name == "linear") return Interpolation::kLinear;
  if (name == "cubic") return Interpolation::kCubic;
  if (name == "area") return Interpolation::kArea;
  throw InvalidArgument("resize: interpolation '" + name + "' is not supported; allowed: nearest, linear, cubic, area");
}

const char* InterpolationName(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::kNearest: return "nearest";
    case Interpolation::kLinear: return "linear";
    case Interpolation::kCubic: return "cubic";
    case Interpolation::kArea: return "area";
  }
  return "unknown";
}

ImageView ResizedImage::view() const {
  if (type == PixelType::kU16) return u16.view();
  if (type == PixelType::kF32) return f32.view();
  return u8.view();
}

ResizedImage Resize(const ImageView& image, int width, int height, Interpolation interpolation) {
  if (image.empty()) throw InvalidArgument("resize: image is empty (" + image.Describe() + ")");
  const int depth = CvDepth(image.type);
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw TypeMismatch("resize: image: " + std::to_string(image.channels) +
                       " channels is not supported; allowed: 1, 3 or 4");
  if (width < 1 || height < 1)
    throw InvalidArgument("resize: output size must be at least 1x1, got width=" + std::to_string(width) +
                          ", height=" + std::to_string(height));
  const int cv_type = CV_MAKETYPE(depth, image.channels);
  const cv::Mat src = WrapOrCopy(image, cv_type);
  cv::Mat dst;
  cv::resize(src, dst, cv::Size(width, height), 0.0, 0.0, CvInterpolation(interpolation));

  ResizedImage out;
  out.type = image.type;
  if (image.type == PixelType::kU8) {
    out.u8 = FromMat<std::uint8_t>(dst, image.channels);
  } else if (image.type == PixelType::kU16) {
    out.u16 = FromMat<std::uint16_t>(dst, image.channels);
  } else {
    out.f32 = FromMat<float>(dst, image.channels);
    // cv::resize turns inf into NaN (inf * 0 weights) or -inf (negative cubic
    // weights): map every non-finite result back to the invalid marker.
    const float inf = std::numeric_limits<float>::infinity();
    float* p = out.f32.data();
    for (std::size_t i = 0; i < out.f32.size(); ++i)
      if (!std::isfinite(p[i])) p[i] = inf;
  }
  return out;
}

}  // namespace segstereo
