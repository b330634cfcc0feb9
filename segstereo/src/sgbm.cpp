#include "segstereo/sgbm.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <utility>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace segstereo {

namespace {

// OpenCV's disparity output is int16 with 4 fractional bits, so every searched
// disparity (and the invalid code min_disparity - 1) must lie in [-2048, 2047].
constexpr int kOpenCvDisparityLimit = 2048;

std::string Field(const char* name, int value) {
  return std::string("SgbmOptions.") + name + " = " + std::to_string(value);
}

// cv::setNumThreads is process-wide: set it to 1 while any RunSgbm call is
// running and restore the previous value when the last one leaves (also when
// OpenCV throws). The count makes concurrent calls (e.g. from Python threads
// with the GIL released) restore the caller's value, not another call's 1;
// it only guards OpenCV's global, segstereo itself keeps no state.
class ScopedOpenCvSingleThread {
 public:
  ScopedOpenCvSingleThread() {
    std::lock_guard<std::mutex> lock(State().mutex);
    if (State().users++ == 0) {
      State().saved = cv::getNumThreads();
      cv::setNumThreads(1);
    }
  }
  ~ScopedOpenCvSingleThread() {
    std::lock_guard<std::mutex> lock(State().mutex);
    if (--State().users == 0) cv::setNumThreads(State().saved);
  }
  ScopedOpenCvSingleThread(const ScopedOpenCvSingleThread&) = delete;
  ScopedOpenCvSingleThread& operator=(const ScopedOpenCvSingleThread&) = delete;

 private:
  struct Shared {
    std::mutex mutex;
    int users = 0;
    int saved = 1;
  };
  static Shared& State() {
    static Shared shared;
    return shared;
  }
};

template <class T>
T MaxSample(const ImageView& v, int channels_used) {
  T m = 0;
  for (int y = 0; y < v.height; ++y) {
    const T* row = v.row<T>(y);
    for (int x = 0; x < v.width; ++x)
      for (int c = 0; c < channels_used; ++c) m = std::max(m, row[x * v.channels + c]);
  }
  return m;
}

// Copies a view into an 8-bit cv::Mat with 1 or 3 channels (alpha dropped),
// scaling uint16 by `u16_factor`. A copy also turns any stride into OpenCV's.
cv::Mat ToMat8(const ImageView& v, double u16_factor) {
  const int out_c = v.channels == 1 ? 1 : 3;
  cv::Mat mat(v.height, v.width, CV_8UC(out_c));
  for (int y = 0; y < v.height; ++y) {
    std::uint8_t* dst = mat.ptr<std::uint8_t>(y);
    if (v.type == PixelType::kU8) {
      const std::uint8_t* src = v.row<std::uint8_t>(y);
      if (v.channels == out_c) {
        std::memcpy(dst, src, static_cast<std::size_t>(v.width) * static_cast<std::size_t>(out_c));
      } else {
        for (int x = 0; x < v.width; ++x)
          for (int c = 0; c < out_c; ++c) dst[x * out_c + c] = src[x * v.channels + c];
      }
    } else {
      const std::uint16_t* src = v.row<std::uint16_t>(y);
      for (int x = 0; x < v.width; ++x)
        for (int c = 0; c < out_c; ++c) {
          const long s = std::lround(static_cast<double>(src[x * v.channels + c]) * u16_factor);
          dst[x * out_c + c] = static_cast<std::uint8_t>(std::clamp(s, 0L, 255L));
        }
    }
  }
  return mat;
}

int ToCvMode(SgbmMode mode) {
  switch (mode) {
    case SgbmMode::kSgbm: return cv::StereoSGBM::MODE_SGBM;
    case SgbmMode::kHH: return cv::StereoSGBM::MODE_HH;
    case SgbmMode::kSgbm3Way: return cv::StereoSGBM::MODE_SGBM_3WAY;
    case SgbmMode::kHH4: return cv::StereoSGBM::MODE_HH4;
  }
  throw InvalidArgument("SgbmOptions.mode: unknown mode");
}

// Penalties as RunSgbm derives them (cn: the channels OpenCV sees).
std::pair<int, int> Penalties(const SgbmOptions& options, int cn) {
  const int bs2 = options.block_size * options.block_size;
  const int p1 = options.p1 > 0 ? options.p1 : 8 * cn * bs2;
  const int p2 = options.p2 > 0 ? options.p2 : 32 * cn * bs2;
  if (p2 <= p1)
    throw InvalidArgument("SgbmOptions: p2 (" + std::to_string(p2) + (options.p2 > 0 ? "" : ", derived") +
                          ") must be greater than p1 (" + std::to_string(p1) + (options.p1 > 0 ? "" : ", derived") + ")");
  return {p1, p2};
}

cv::Ptr<cv::StereoSGBM> MakeSgbm(const SgbmOptions& options, int cn) {
  const auto [p1, p2] = Penalties(options, cn);
  return cv::StereoSGBM::create(options.min_disparity, options.NumDisparities(), options.block_size, p1, p2,
                                options.disp12_max_diff, options.pre_filter_cap, options.uniqueness_ratio,
                                options.speckle_window_size, options.speckle_range, ToCvMode(options.mode));
}

}  // namespace

int SgbmOptions::NumDisparities() const { return ((ndisp + 15) / 16) * 16; }

void SgbmOptions::Check() const {
  if (ndisp < 1 || ndisp > kOpenCvDisparityLimit * 2)
    throw InvalidArgument(Field("ndisp", ndisp) + " is out of range; allowed: 1 .. " +
                          std::to_string(kOpenCvDisparityLimit * 2));
  if (min_disparity < -kOpenCvDisparityLimit + 1 || min_disparity + NumDisparities() > kOpenCvDisparityLimit)
    throw InvalidArgument(Field("min_disparity", min_disparity) + " with ndisp " + std::to_string(ndisp) +
                          " (rounded to " + std::to_string(NumDisparities()) +
                          ") is out of range; OpenCV's int16 output needs min_disparity >= -2047 and "
                          "min_disparity + rounded ndisp <= 2048");
  if (block_size < 1 || block_size > 255 || block_size % 2 == 0)
    throw InvalidArgument(Field("block_size", block_size) + " is not allowed; it must be odd, 1 .. 255");
  if (p1 < 0) throw InvalidArgument(Field("p1", p1) + " is negative; allowed: >= 0 (0 = derive)");
  if (p2 < 0) throw InvalidArgument(Field("p2", p2) + " is negative; allowed: >= 0 (0 = derive)");
  if (p1 > 0 && p2 > 0 && p2 <= p1)
    throw InvalidArgument("SgbmOptions.p2 (" + std::to_string(p2) + ") must be greater than p1 (" +
                          std::to_string(p1) + ")");
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100)
    throw InvalidArgument(Field("uniqueness_ratio", uniqueness_ratio) + " is out of range; allowed: 0 .. 100");
  if (speckle_window_size < 0)
    throw InvalidArgument(Field("speckle_window_size", speckle_window_size) + " is negative; allowed: >= 0 (0 = off)");
  if (speckle_range < 0)
    throw InvalidArgument(Field("speckle_range", speckle_range) + " is negative; allowed: >= 0");
  if (pre_filter_cap < 1 || pre_filter_cap > 63)
    throw InvalidArgument(Field("pre_filter_cap", pre_filter_cap) + " is out of range; allowed: 1 .. 63");
  if (mode != SgbmMode::kSgbm && mode != SgbmMode::kHH && mode != SgbmMode::kSgbm3Way && mode != SgbmMode::kHH4)
    throw InvalidArgument("SgbmOptions.mode: unknown mode");
}

DisparityImage RunSgbm(const ImageView& left, const ImageView& right, const SgbmOptions& options) {
  options.Check();
  CheckInputImage(left, "RunSgbm: left");
  CheckInputImage(right, "RunSgbm: right");
  CheckSameShape(left, right, "RunSgbm: left", "right");

  double u16_factor = 1.0;
  const int used_channels = left.channels == 1 ? 1 : 3;
  if (left.type == PixelType::kU16) {
    const int m = std::max(MaxSample<std::uint16_t>(left, used_channels), MaxSample<std::uint16_t>(right, used_channels));
    u16_factor = m > 0 ? 255.0 / m : 0.0;
  }
  cv::Mat l8 = ToMat8(left, u16_factor), r8 = ToMat8(right, u16_factor);

  const int cn = l8.channels();
  Penalties(options, cn);  // before the padding copies below
  const int num_disp = options.NumDisparities();

  // Pad so that OpenCV's never-matched border columns fall in the padding.
  const int pad_l = options.pad_left ? std::max(0, options.min_disparity + num_disp) : 0;
  const int pad_r = options.pad_left ? std::max(0, -options.min_disparity) : 0;
  if (pad_l > 0 || pad_r > 0) {
    cv::copyMakeBorder(l8, l8, 0, 0, pad_l, pad_r, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(r8, r8, 0, 0, pad_l, pad_r, cv::BORDER_REPLICATE);
  }

  cv::Mat raw;
  {
    ScopedOpenCvSingleThread single_thread;
    try {
      MakeSgbm(options, cn)->compute(l8, r8, raw);
    } catch (const cv::Exception& e) {
      throw InvalidArgument(std::string("RunSgbm: OpenCV StereoSGBM failed on ") + left.Describe() + " input: " +
                            e.what());
    }
  }
  if (raw.type() != CV_16SC1 || raw.rows != left.height || raw.cols != left.width + pad_l + pad_r)
    throw InvalidArgument("RunSgbm: unexpected OpenCV output " + cv::typeToString(raw.type()));

  DisparityImage out(left.width, left.height);
  // OpenCV marks "no match" with (min_disparity - 1) * 16; anything below the range is invalid.
  const int invalid_below = options.min_disparity * 16;
  const float inf = std::numeric_limits<float>::infinity();
  for (int y = 0; y < left.height; ++y) {
    const std::int16_t* src = raw.ptr<std::int16_t>(y) + pad_l;
    float* dst = out.row(y);
    for (int x = 0; x < left.width; ++x)
      dst[x] = src[x] < invalid_below ? inf : static_cast<float>(src[x]) / 16.0f;
  }
  return out;
}

void RunOpenCvSgbm(const ImageView& left, const ImageView& right, const SgbmOptions& options, std::int16_t* out,
                   std::ptrdiff_t out_stride) {
  options.Check();
  if (options.pad_left)
    throw InvalidArgument("RunOpenCvSgbm: SgbmOptions.pad_left must be false (this call passes the views to OpenCV "
                          "as they are)");
  CheckInputImage(left, "RunOpenCvSgbm: left");
  CheckInputImage(right, "RunOpenCvSgbm: right");
  CheckSameShape(left, right, "RunOpenCvSgbm: left", "right");
  if (left.type != PixelType::kU8 || (left.channels != 1 && left.channels != 3))
    throw TypeMismatch("RunOpenCvSgbm: OpenCV's StereoSGBM takes uint8 views of 1 or 3 channels, got " +
                       left.Describe() + " (RunSgbm converts other types)");
  if (left.stride <= 0 || right.stride <= 0)
    throw InvalidArgument("RunOpenCvSgbm: the views' rows must be in memory order (positive strides, got " +
                          std::to_string(left.stride) + " and " + std::to_string(right.stride) + ")");
  if (out == nullptr) throw InvalidArgument("RunOpenCvSgbm: out is null");
  if (out_stride < static_cast<std::ptrdiff_t>(left.width) * 2)
    throw InvalidArgument("RunOpenCvSgbm: out_stride " + std::to_string(out_stride) + " is below a row of " +
                          std::to_string(left.width) + " int16 values");
  const int cv_type = CV_8UC(left.channels);
  // Headers on the caller's memory: no copy (OpenCV only reads the views).
  const cv::Mat l(left.height, left.width, cv_type, const_cast<std::uint8_t*>(left.data),
                  static_cast<std::size_t>(left.stride));
  const cv::Mat r(right.height, right.width, cv_type, const_cast<std::uint8_t*>(right.data),
                  static_cast<std::size_t>(right.stride));
  cv::Mat disp(left.height, left.width, CV_16SC1, out, static_cast<std::size_t>(out_stride));
  const void* const target = disp.data;
  ScopedOpenCvSingleThread single_thread;
  try {
    MakeSgbm(options, left.channels)->compute(l, r, disp);
  } catch (const cv::Exception& e) {
    throw InvalidArgument(std::string("RunOpenCvSgbm: OpenCV StereoSGBM failed on ") + left.Describe() + " input: " +
                          e.what());
  }
  // compute() keeps a header of the right size and type; had it allocated
  // anew, the result would not be in the caller's buffer.
  if (disp.data != target) throw InvalidArgument("RunOpenCvSgbm: OpenCV did not write into the given buffer");
}

}  // namespace segstereo
