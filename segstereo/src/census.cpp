#include "segstereo/census.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__SSSE3__)
#include <tmmintrin.h>
#endif

#include "grey_rgb.hpp"
#include "segstereo/errors.hpp"

namespace segstereo {

int CensusPattern::radius_x() const {
  int r = 0;
  for (const auto& p : pairs) r = std::max({r, std::abs(p.dx1), std::abs(p.dx2)});
  return r;
}

int CensusPattern::radius_y() const {
  int r = 0;
  for (const auto& p : pairs) r = std::max({r, std::abs(p.dy1), std::abs(p.dy2)});
  return r;
}

void CensusPattern::Check() const {
  if (pairs.empty() || pairs.size() > 64)
    throw InvalidArgument("CensusPattern '" + name + "' must have 1 to 64 comparisons, has " +
                          std::to_string(pairs.size()));
  if (radius_x() > 15 || radius_y() > 15)
    throw InvalidArgument("CensusPattern '" + name + "': offsets must be within +-15 pixels");
}

CensusPattern DenseCensus(int width, int height) {
  if (width < 1 || height < 1 || width % 2 == 0 || height % 2 == 0 || width * height - 1 > 64 ||
      width * height < 2)
    throw InvalidArgument("DenseCensus: window must be odd-sized with 2 to 65 pixels, got " +
                          std::to_string(width) + "x" + std::to_string(height));
  CensusPattern p;
  p.name = "dense" + std::to_string(width) + "x" + std::to_string(height);
  for (int dy = -height / 2; dy <= height / 2; ++dy)
    for (int dx = -width / 2; dx <= width / 2; ++dx)
      if (dx || dy) p.pairs.push_back({dx, dy, 0, 0});
  return p;
}

CensusPattern SparseCensus(int width, int height, int step) {
  if (width < 1 || height < 1 || width % 2 == 0 || height % 2 == 0 || step < 1)
    throw InvalidArgument("SparseCensus: window must be odd-sized and step >= 1");
  CensusPattern p;
  p.name = "sparse" + std::to_string(width) + "x" + std::to_string(height) + "s" + std::to_string(step);
  for (int dy = -height / 2; dy <= height / 2; dy += step)
    for (int dx = -width / 2; dx <= width / 2; dx += step)
      if (dx || dy) p.pairs.push_back({dx, dy, 0, 0});
  p.Check();
  return p;
}

CensusPattern NamedCensus(const std::string& name) {
  if (name == "dense5x5") return DenseCensus(5, 5);
  if (name == "dense7x7") return DenseCensus(7, 7);
  if (name == "dense9x7") return DenseCensus(9, 7);
  if (name == "sparse9x7") {
    CensusPattern p = SparseCensus(9, 7, 2);
    p.name = "sparse9x7";
    return p;
  }
  throw InvalidArgument("unknown census pattern '" + name + "'; allowed: dense5x5, dense7x7, dense9x7, sparse9x7");
}

void GreyRow(const ImageView& image, int y, std::uint16_t* o) {
  const int c = image.channels, w = image.width;
  auto convert = [&](const auto* row, int x) {
    if (c == 1) {
      for (; x < w; ++x) o[x] = row[x];
    } else {
      for (; x < w; ++x) {
        const auto* p = row + static_cast<std::ptrdiff_t>(x) * c;
        o[x] = static_cast<std::uint16_t>((std::uint32_t{p[0]} + 2u * p[1] + p[2] + 2u) >> 2);
      }
    }
  };
  if (image.type == PixelType::kU8) {
    const std::uint8_t* row = image.row<std::uint8_t>(y);
    convert(row, c == 3 ? detail::GreyRgb8Fast(row, w, o) : 0);
  } else {
    convert(image.row<std::uint16_t>(y), 0);
  }
}

Image<std::uint16_t> ToGrey16(const ImageView& image) {
  CheckInputImage(image, "image");
  Image<std::uint16_t> out(image.width, image.height);
  for (int y = 0; y < image.height; ++y) GreyRow(image, y, out.row(y));
  return out;
}

GreyRowRing::GreyRowRing(const ImageView& view, int radius)
    : view_(view), radius_(radius), rows_(static_cast<std::size_t>(2 * radius + 1)) {
  CheckInputImage(view, "image");
  if (radius < 0) throw InvalidArgument("GreyRowRing: radius must be >= 0");
  for (auto& r : rows_) r.assign(static_cast<std::size_t>(view.width), 0);
  tags_.assign(rows_.size(), -1);
}

void GreyRowRing::Window(int y, std::vector<const std::uint16_t*>* out) {
  out->resize(static_cast<std::size_t>(2 * radius_ + 1));
  for (int dy = -radius_; dy <= radius_; ++dy)
    (*out)[static_cast<std::size_t>(dy + radius_)] = Row(std::clamp(y + dy, 0, view_.height - 1));
}

const std::uint16_t* GreyRowRing::Row(int y) {
  const std::size_t slot = static_cast<std::size_t>(y) % rows_.size();
  if (tags_[slot] != y) {
    tags_[slot] = y;
    GreyRow(view_, y, rows_[slot].data());
  }
  return rows_[slot].data();
}

namespace {

// Rows padded by replication so that the inner loop has no bounds checks
// (and vectorises): pad[r][x + rx] = rows[r][clamp(x)]. `pad` holds
// (w + 2 rx) * (2 ry + 1) values.
void PadRowsInto(const std::uint16_t* const* rows, int w, int rx, int ry, std::uint16_t* pad) {
  const int pw = w + 2 * rx;
  for (int r = 0; r <= 2 * ry; ++r) {
    const std::uint16_t* src = rows[r];
    std::uint16_t* dst = pad + static_cast<std::size_t>(r) * static_cast<std::size_t>(pw);
    for (int x = 0; x < rx; ++x) {
      dst[x] = src[0];
      dst[pw - 1 - x] = src[w - 1];
    }
    std::copy(src, src + w, dst + rx);
  }
}

const std::uint16_t* PadRows(const std::uint16_t* const* rows, int w, int rx, int ry, std::vector<std::uint16_t>* scratch) {
  scratch->resize(static_cast<std::size_t>(w + 2 * rx) * static_cast<std::size_t>(2 * ry + 1));
  PadRowsInto(rows, w, rx, ry, scratch->data());
  return scratch->data();
}

template <class Word>
void CensusRowT(const std::uint16_t* const* rows, int w, const CensusPattern& pattern, Word* out,
                std::vector<std::uint16_t>* scratch) {
  const int rx = pattern.radius_x(), ry = pattern.radius_y();
  const std::size_t pw = static_cast<std::size_t>(w + 2 * rx);
  const std::uint16_t* pad = PadRows(rows, w, rx, ry, scratch);
  std::fill(out, out + w, Word{0});
  for (std::size_t k = 0; k < pattern.pairs.size(); ++k) {
    const CensusPair& p = pattern.pairs[k];
    const std::uint16_t* a = pad + static_cast<std::size_t>(p.dy1 + ry) * pw + static_cast<std::size_t>(rx + p.dx1);
    const std::uint16_t* b = pad + static_cast<std::size_t>(p.dy2 + ry) * pw + static_cast<std::size_t>(rx + p.dx2);
    for (int x = 0; x < w; ++x) out[x] |= static_cast<Word>(static_cast<Word>(a[x] < b[x]) << k);
  }
}

}  // namespace

void CensusRow(const std::uint16_t* const* rows, int width, const CensusPattern& pattern, std::uint64_t* out,
               std::vector<std::uint16_t>* scratch) {
  CensusRowT(rows, width, pattern, out, scratch);
}

namespace {

#if defined(__SSE2__)
// A dense centred window with the offsets known at compile time: each
// comparison is one load at a constant displacement from a row pointer,
// where the generic loop reloads its pointer and bit mask per comparison
// (24 pointers and masks do not fit in registers). Eight pixels at a time,
// from x until fewer than eight are left; returns where it stopped.
// rows_pad: the 2 RY + 1 padded, biased rows, each at its pixel 0.
template <int RX, int RY>
int DenseRow32(const std::uint16_t* const* rows_pad, int w, std::uint32_t* out) {
  static_assert((2 * RX + 1) * (2 * RY + 1) - 1 <= 32, "at most 32 comparisons");
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rows_pad[RY] + x));
    __m128i lo = _mm_setzero_si128(), hi = _mm_setzero_si128();
    int k = 0;
#pragma GCC unroll 16
    for (int dy = -RY; dy <= RY; ++dy) {
      const std::uint16_t* r = rows_pad[dy + RY] + x;
#pragma GCC unroll 16
      for (int dx = -RX; dx <= RX; ++dx) {
        if (!dx && !dy) continue;
        const __m128i lt = _mm_cmplt_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r + dx)), c);
        const __m128i bit = _mm_set1_epi16(static_cast<short>(1u << (k % 16)));
        if (k < 16) lo = _mm_or_si128(lo, _mm_and_si128(lt, bit));
        else hi = _mm_or_si128(hi, _mm_and_si128(lt, bit));
        ++k;
      }
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), _mm_unpacklo_epi16(lo, hi));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x + 4), _mm_unpackhi_epi16(lo, hi));
  }
  return x;
}
#endif

}  // namespace

void CensusRow32(const std::uint16_t* const* rows, int width, const CensusPattern& pattern, std::uint32_t* out,
                 std::vector<std::uint16_t>* scratch) {
  const std::size_t n = pattern.pairs.size();
  if (n > 32)
    throw InvalidArgument("CensusRow32: pattern '" + pattern.name + "' has " + std::to_string(n) +
                          " comparisons; at most 32 fit");
  const int w = width, rx = pattern.radius_x(), ry = pattern.radius_y();
  const std::size_t pw = static_cast<std::size_t>(w + 2 * rx);
  scratch->resize(pw * static_cast<std::size_t>(2 * ry + 1));
  std::uint16_t* pad = scratch->data();
  PadRowsInto(rows, w, rx, ry, pad);
  // Biased by 0x8000, values compare as signed 16-bit integers in the
  // order of the unsigned ones (SSE2 has only signed 16-bit compares).
  for (std::size_t i = 0; i < scratch->size(); ++i) pad[i] = static_cast<std::uint16_t>(pad[i] ^ 0x8000u);
  const std::uint16_t* pa[32];
  const std::uint16_t* pb[32];
  bool centred = true;  // every second point the centre (dense patterns): one load serves all pairs
  for (std::size_t k = 0; k < n; ++k) {
    const CensusPair& p = pattern.pairs[k];
    pa[k] = pad + static_cast<std::size_t>(p.dy1 + ry) * pw + static_cast<std::size_t>(rx + p.dx1);
    pb[k] = pad + static_cast<std::size_t>(p.dy2 + ry) * pw + static_cast<std::size_t>(rx + p.dx2);
    centred = centred && p.dx2 == 0 && p.dy2 == 0;
  }
  int x = 0;
#if defined(__SSE2__)
  // dense5x5, the plane selection's default; DenseCensus defines its order (bit k is pair k).
  static const std::vector<CensusPair> kDense5x5 = DenseCensus(5, 5).pairs;
  if (pattern.pairs == kDense5x5) {
    const std::uint16_t* rp[5];
    for (int j = 0; j < 5; ++j) rp[j] = pad + static_cast<std::size_t>(j) * pw + static_cast<std::size_t>(rx);
    x = DenseRow32<2, 2>(rp, w, out);
  }
  // Eight pixels at a time, all comparisons in registers: bits 0-15 and
  // 16-31 in two 16-bit words per pixel, interleaved into 32-bit words.
  const std::size_t nlo = std::min<std::size_t>(n, 16);
  __m128i bit[32];
  for (std::size_t k = 0; k < n; ++k) bit[k] = _mm_set1_epi16(static_cast<short>(1u << (k % 16)));
  auto load = [](const std::uint16_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  for (; x + 8 <= w; x += 8) {
    __m128i lo = _mm_setzero_si128(), hi = _mm_setzero_si128();
    if (centred) {
      const __m128i c = load(pb[0] + x);
      for (std::size_t k = 0; k < nlo; ++k) lo = _mm_or_si128(lo, _mm_and_si128(_mm_cmplt_epi16(load(pa[k] + x), c), bit[k]));
      for (std::size_t k = nlo; k < n; ++k) hi = _mm_or_si128(hi, _mm_and_si128(_mm_cmplt_epi16(load(pa[k] + x), c), bit[k]));
    } else {
      for (std::size_t k = 0; k < nlo; ++k)
        lo = _mm_or_si128(lo, _mm_and_si128(_mm_cmplt_epi16(load(pa[k] + x), load(pb[k] + x)), bit[k]));
      for (std::size_t k = nlo; k < n; ++k)
        hi = _mm_or_si128(hi, _mm_and_si128(_mm_cmplt_epi16(load(pa[k] + x), load(pb[k] + x)), bit[k]));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), _mm_unpacklo_epi16(lo, hi));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x + 4), _mm_unpackhi_epi16(lo, hi));
  }
#endif
  for (; x < w; ++x) {  // the rest (and every pixel without SSE2)
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (static_cast<std::int16_t>(pa[k][x]) < static_cast<std::int16_t>(pb[k][x])) v |= std::uint32_t{1} << k;
    out[x] = v;
  }
}

std::uint64_t CensusPixel(const std::uint16_t* const* rows, int width, int x, const CensusPattern& pattern) {
  const int ry = pattern.radius_y();
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < pattern.pairs.size(); ++k) {
    const CensusPair& p = pattern.pairs[k];
    const std::uint16_t a = rows[p.dy1 + ry][std::clamp(x + p.dx1, 0, width - 1)];
    const std::uint16_t b = rows[p.dy2 + ry][std::clamp(x + p.dx2, 0, width - 1)];
    if (a < b) v |= std::uint64_t{1} << k;
  }
  return v;
}

CensusSampler::CensusSampler(const CensusPattern& pattern) : pattern_(pattern) {
  pattern_.Check();
  rx_ = pattern_.radius_x();
  ry_ = pattern_.radius_y();
#if defined(__SSE2__)
  // Dense: every window pixel but the centre against the centre, row-major
  // (DenseCensus's order, so bit k is the k-th pixel), one row in 8 lanes.
  if (2 * rx_ + 1 <= 8 && static_cast<int>(pattern_.pairs.size()) == (2 * rx_ + 1) * (2 * ry_ + 1) - 1) {
    dense_ = pattern_.pairs == DenseCensus(2 * rx_ + 1, 2 * ry_ + 1).pairs;
  }
#endif
}

std::uint64_t CensusSampler::Pixel(const std::uint16_t* const* rows, int width, int x) const {
#if defined(__SSE2__)
  if (dense_ && x - rx_ >= 0 && x - rx_ + 8 <= width) {
    // Unsigned 16-bit "a < centre" as a signed compare of biased values.
    const __m128i bias = _mm_set1_epi16(static_cast<short>(0x8000));
    const __m128i c = _mm_set1_epi16(static_cast<short>(rows[ry_][x] ^ 0x8000));
    if (rx_ == 2 && ry_ == 2) {
      // dense5x5 (the plane selection's default): unrolled, two rows per
      // mask; bits 0-4 row 0, 5-9 row 1, 10-13 row 2 without the centre,
      // 14-18 row 3, 19-23 row 4, as the loop below.
      auto lt = [&](int r) {
        return _mm_cmplt_epi16(_mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(rows[r] + x - 2)), bias), c);
      };
      const unsigned m01 = static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(lt(0), lt(1))));
      const unsigned m23 = static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(lt(2), lt(3))));
      const unsigned m4 = static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(lt(4), lt(4))));
      const unsigned r2 = m23 & 0x1Fu;
      return std::uint64_t{(m01 & 0x1Fu) | (((m01 >> 8) & 0x1Fu) << 5) | (((r2 & 3u) | ((r2 >> 3) << 2)) << 10) |
                           (((m23 >> 8) & 0x1Fu) << 14) | ((m4 & 0x1Fu) << 19)};
    }
    const int n = 2 * rx_ + 1;
    const unsigned keep = (1u << n) - 1;
    std::uint64_t v = 0;
    int bit = 0;
    for (int r = 0; r <= 2 * ry_; ++r) {
      const __m128i a = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(rows[r] + x - rx_)), bias);
      const __m128i lt = _mm_cmplt_epi16(a, c);
      unsigned m = static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(lt, lt))) & keep;
      if (r == ry_) {  // the centre is not compared with itself
        m = (m & ((1u << rx_) - 1)) | ((m >> (rx_ + 1)) << rx_);
        v |= std::uint64_t{m} << bit;
        bit += n - 1;
      } else {
        v |= std::uint64_t{m} << bit;
        bit += n;
      }
    }
    return v;
  }
#endif
  return CensusPixel(rows, width, x, pattern_);
}

std::uint64_t CensusPixelReference(const Image<std::uint16_t>& grey, int x, int y, const CensusPattern& pattern) {
  auto at = [&](int xx, int yy) {
    return grey.at(std::clamp(xx, 0, grey.width() - 1), std::clamp(yy, 0, grey.height() - 1));
  };
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < pattern.pairs.size(); ++k) {
    const CensusPair& p = pattern.pairs[k];
    if (at(x + p.dx1, y + p.dy1) < at(x + p.dx2, y + p.dy2)) v |= std::uint64_t{1} << k;
  }
  return v;
}

CensusImage32::CensusImage32(const ImageView& view, const CensusPattern& pattern, int bands, BlockPool* pool)
    : view_(view), pattern_(pattern) {
  pattern_.Check();
  if (pattern_.pairs.size() > 32)
    throw InvalidArgument("CensusImage32: the pattern has " + std::to_string(pattern_.pairs.size()) +
                          " comparisons; at most 32 fit a 32-bit word");
  CheckInputImage(view, "CensusImage32 view");
  bands_ = std::clamp(bands, 1, view.height);
  words_ = PageArray<std::uint32_t>(static_cast<std::size_t>(view.width) * static_cast<std::size_t>(view.height), pool);
}

bool CensusImage32::ComputeNext() {
  const int b = next_.fetch_add(1, std::memory_order_relaxed);
  if (b >= bands_) return false;
  const int h = view_.height, w = view_.width;
  const int y0 = static_cast<int>(static_cast<std::int64_t>(h) * b / bands_);
  const int y1 = static_cast<int>(static_cast<std::int64_t>(h) * (b + 1) / bands_);
  // The grey rows stream through a ring (no grey frame).
  try {
    GreyRowRing grey(view_, pattern_.radius_y());
    std::vector<std::uint16_t> scratch;
    std::vector<const std::uint16_t*> rows;
    std::uint32_t* out = words_.get();
    for (int y = y0; y < y1; ++y) {
      grey.Window(y, &rows);
      CensusRow32(rows.data(), w, pattern_, out + static_cast<std::size_t>(y) * static_cast<std::size_t>(w), &scratch);
    }
  } catch (...) {
    failed_.store(true);  // nobody may wait for this band
    throw;
  }
  done_.fetch_add(1, std::memory_order_release);
  return true;
}

void CensusImage32::Finish() {
  while (ComputeNext()) {
  }
  // Bands taken by other threads: each is a few milliseconds of work.
  while (!complete()) {
    if (failed_.load()) throw std::runtime_error("CensusImage32: a band failed in another thread");
    std::this_thread::yield();
  }
}

}  // namespace segstereo
