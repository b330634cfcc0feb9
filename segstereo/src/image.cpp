#include "segstereo/image.hpp"

#include <cstring>
#include <sstream>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

namespace segstereo {

std::size_t BytesPerSample(PixelType type) {
  switch (type) {
    case PixelType::kU8: return 1;
    case PixelType::kU16: return 2;
    case PixelType::kI32: return 4;
    case PixelType::kF32: return 4;
  }
  throw InvalidArgument("BytesPerSample: unknown pixel type");
}

const char* PixelTypeName(PixelType type) {
  switch (type) {
    case PixelType::kU8: return "uint8";
    case PixelType::kU16: return "uint16";
    case PixelType::kI32: return "int32";
    case PixelType::kF32: return "float32";
  }
  return "unknown";
}

std::string ImageView::Describe() const {
  std::ostringstream s;
  s << width << "x" << height << "x" << channels << " " << PixelTypeName(type);
  return s.str();
}

namespace {

// CheckInputImage without the sample type: size, data, channels, stride.
void CheckInputShape(const ImageView& view, const char* what) {
  if (view.width <= 0 || view.height <= 0)
    throw InvalidArgument(std::string(what) + ": image is empty (" + std::to_string(view.width) + "x" +
                          std::to_string(view.height) + "); width and height must be at least 1");
  if (view.data == nullptr) throw InvalidArgument(std::string(what) + ": image has no data");
  if (view.channels != 1 && view.channels != 3 && view.channels != 4)
    throw TypeMismatch(std::string(what) + ": " + std::to_string(view.channels) +
                       " channels is not supported; allowed: 1 (grey), 3 (RGB/BGR) or 4 (alpha dropped)");
  const std::ptrdiff_t row_bytes =
      static_cast<std::ptrdiff_t>(view.width) * view.channels * static_cast<std::ptrdiff_t>(BytesPerSample(view.type));
  const std::ptrdiff_t abs_stride = view.stride < 0 ? -view.stride : view.stride;
  if (view.height > 1 && abs_stride < row_bytes)
    throw InvalidArgument(std::string(what) + ": row stride " + std::to_string(view.stride) +
                          " bytes is smaller than a row (" + std::to_string(row_bytes) + " bytes)");
}

}  // namespace

Image<std::uint16_t> FloatToU16(const ImageView& view, const char* what) {
  if (view.type != PixelType::kF32)
    throw TypeMismatch(std::string(what) + ": FloatToU16 takes float32 samples, got " + PixelTypeName(view.type));
  CheckInputShape(view, what);
  Image<std::uint16_t> out(view.width, view.height, view.channels);
  const std::size_t n = static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.channels);
  for (int y = 0; y < view.height; ++y) {
    const std::uint8_t* in = view.data + static_cast<std::ptrdiff_t>(y) * view.stride;
    std::uint16_t* o = out.row(y);
    // v * 65535 is exact in double (24 + 16 bits), + 0.5 then truncation is
    // round(), halves up, for v >= 0. A bad sample (NaN fails both
    // comparisons) is written as 0 and only sets the flag: the row is
    // searched for it afterwards, for the message.
    bool bad = false;
    std::size_t k = 0;
#if defined(__SSE4_1__)
    {  // four samples at a time (GCC does not vectorise the float clamp itself)
      const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
      const __m128d scale = _mm_set1_pd(65535.0), half = _mm_set1_pd(0.5);
      __m128 flags = zero;
      for (; k + 4 <= n; k += 4) {
        const __m128 v = _mm_loadu_ps(reinterpret_cast<const float*>(in + k * sizeof(float)));
        flags = _mm_or_ps(flags, _mm_or_ps(_mm_cmpnge_ps(v, zero), _mm_cmpgt_ps(v, one)));  // NaN: not >= 0
        const __m128 c = _mm_min_ps(_mm_max_ps(v, zero), one);  // maxps gives its second operand for NaN: 0
        const __m128i lo = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(c), scale), half));
        const __m128i hi = _mm_cvttpd_epi32(_mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(c, c)), scale), half));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(o + k), _mm_packus_epi32(_mm_unpacklo_epi64(lo, hi), lo));
      }
      bad = _mm_movemask_ps(flags) != 0;
    }
#endif
    for (; k < n; ++k) {
      float v;
      std::memcpy(&v, in + k * sizeof(float), sizeof v);  // a C++ caller's rows need not be aligned
      const bool ok = v >= 0.0f && v <= 1.0f;
      bad |= !ok;
      o[k] = static_cast<std::uint16_t>(static_cast<double>(ok ? v : 0.0f) * 65535.0 + 0.5);
    }
    if (!bad) continue;
    for (std::size_t k = 0; k < n; ++k) {  // the first bad sample of the row, for the message
      float v;
      std::memcpy(&v, in + k * sizeof(float), sizeof v);
      if (v >= 0.0f && v <= 1.0f) continue;
      std::ostringstream s;
      s << what << ": sample (x=" << k / static_cast<std::size_t>(view.channels) << ", y=" << y << ", channel "
        << k % static_cast<std::size_t>(view.channels) << ") is " << v
        << "; float images must hold finite values in [0, 1]";
      if (v > 1.0f && v <= 255.0f) s << " (8-bit data as float: divide by 255)";
      throw InvalidArgument(s.str());
    }
  }
  return out;
}

void CheckInputImage(const ImageView& view, const char* what) {
  // The checks in CheckInputShape's order, the type after the size and the data.
  if (view.width > 0 && view.height > 0 && view.data != nullptr && view.type != PixelType::kU8 &&
      view.type != PixelType::kU16)
    throw TypeMismatch(std::string(what) + ": pixel type " + PixelTypeName(view.type) +
                       " is not supported; allowed: uint8 or uint16" +
                       (view.type == PixelType::kF32 ? " (float32 in [0, 1]: FloatToU16, or StereoMatcher::Compute)" : ""));
  CheckInputShape(view, what);
}

void CheckSameShape(const ImageView& a, const ImageView& b, const char* what_a, const char* what_b) {
  // Sizes as width x height x channels (numpy users think (H, W, C): say so).
  const auto got = [&] { return ", got " + a.Describe() + " and " + b.Describe() + " (width x height x channels)"; };
  if (a.width != b.width || a.height != b.height)
    throw InvalidArgument(std::string(what_a) + " and " + what_b + " must have the same size" + got());
  if (a.channels != b.channels)
    throw InvalidArgument(std::string(what_a) + " and " + what_b + " must have the same channel count" + got());
  if (a.type != b.type)
    throw InvalidArgument(std::string(what_a) + " and " + what_b + " must have the same pixel type" + got());
}

template <class T>
Image<T> CopyToImage(const ImageView& view) {
  if (view.type != PixelTypeOf<T>())
    throw TypeMismatch(std::string("CopyToImage: view holds ") + PixelTypeName(view.type) + ", expected " +
                       PixelTypeName(PixelTypeOf<T>()));
  Image<T> out(view.width, view.height, view.channels);
  const std::size_t row_bytes = static_cast<std::size_t>(out.stride_bytes());
  for (int y = 0; y < view.height; ++y) std::memcpy(out.row(y), view.row<T>(y), row_bytes);
  return out;
}

template Image<std::uint8_t> CopyToImage<std::uint8_t>(const ImageView&);
template Image<std::uint16_t> CopyToImage<std::uint16_t>(const ImageView&);
template Image<std::int32_t> CopyToImage<std::int32_t>(const ImageView&);
template Image<float> CopyToImage<float>(const ImageView&);

}  // namespace segstereo
