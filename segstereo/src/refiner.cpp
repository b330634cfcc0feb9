#include "segstereo/refiner.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <vector>

#include "segstereo/errors.hpp"

namespace segstereo {

void RefinerOptions::Check() const {
  if (radius < 1 || radius > kMaxRadius)
    throw InvalidArgument("RefinerOptions.radius must be in [1, " + std::to_string(kMaxRadius) + "], got " +
                          std::to_string(radius));
  if (window < 1 || window > kMaxWindow || window % 2 == 0)
    throw InvalidArgument("RefinerOptions.window must be odd and in [1, " + std::to_string(kMaxWindow) + "], got " +
                          std::to_string(window));
  if (!(min_margin >= 0 && min_margin <= 1))
    throw InvalidArgument("RefinerOptions.min_margin must be in [0, 1], got " + std::to_string(min_margin));
  if (!std::isfinite(min_disparity) || std::isnan(max_disparity) || max_disparity < min_disparity)
    throw InvalidArgument("RefinerOptions: need a finite min_disparity <= max_disparity");
  NamedCensus(pattern).Check();
}

namespace {

// Interpolated costs are fixed point (x256) so that every sum is an exact
// integer: the streaming path and the oracle agree bit for bit.
constexpr int kFracBits = 8;
constexpr std::int64_t kFracOne = 1 << kFracBits;

int Popcount(std::uint64_t v) { return __builtin_popcountll(v); }

struct PixelPlane {
  bool valid = false;
  std::int64_t base = 0;  // floor(d0)
  std::int64_t frac = 0;  // round((d0 - floor(d0)) * 256), 0..256
};

PixelPlane SplitDisparity(float d0) {
  PixelPlane p;
  if (!std::isfinite(d0)) return p;
  const double fl = std::floor(static_cast<double>(d0));
  p.valid = true;
  p.base = static_cast<std::int64_t>(fl);
  p.frac = static_cast<std::int64_t>(std::lround((static_cast<double>(d0) - fl) * kFracOne));
  return p;
}

// Shared decision rule: from the aggregated curve A[0..2r] (offset delta =
// i - r), `count` contributing pixels and `bits` comparisons, returns the
// refined disparity or d0 itself.
struct Decision {
  double d = 0;
  int kind = 0;  // 0 refined, 1 at edge, 2 ambiguous
};

Decision Decide(const std::int64_t* a, int r, std::int64_t count, int bits, double d0, const RefinerOptions& o) {
  const int n = 2 * r + 1;
  int best = r;
  for (int i = 0; i < n; ++i) {
    const int di = std::abs(i - r), db = std::abs(best - r);
    if (a[i] < a[best] || (a[i] == a[best] && (di < db || (di == db && i < best)))) best = i;
  }
  Decision dec;
  dec.d = d0;
  if (best == 0 || best == n - 1) {
    dec.kind = 1;
    return dec;
  }
  std::int64_t second = std::numeric_limits<std::int64_t>::max();
  for (int i = 0; i < n; ++i)
    if (std::abs(i - best) >= 2) second = std::min(second, a[i]);
  const double margin = second == std::numeric_limits<std::int64_t>::max()
                            ? 1.0
                            : static_cast<double>(second - a[best]) /
                                  (static_cast<double>(count) * bits * static_cast<double>(kFracOne));
  if (margin < o.min_margin) {
    dec.kind = 2;
    return dec;
  }
  double offset = 0;
  if (o.subpixel) {
    const double l = static_cast<double>(a[best - 1]), c = static_cast<double>(a[best]),
                 rr = static_cast<double>(a[best + 1]);
    const double denom = l - 2 * c + rr;
    if (denom > 0) offset = std::clamp((l - rr) / (2 * denom), -0.5, 0.5);
  }
  dec.d = std::clamp(d0 + (best - r) + offset, o.min_disparity, o.max_disparity);
  dec.kind = 0;
  return dec;
}

// A pixel takes part (in its own decision and in its neighbours'
// aggregation) only if every disparity it would compare, base - r ..
// base + r + 1, lands inside the right view: out-of-frame costs would pull
// the minimum towards the border.
bool SearchInside(const PixelPlane& p, int x, int r, int w) {
  return p.valid && x - (p.base + r + 1) >= 0 && x - (p.base - r) < w;
}

void CheckRefineInputs(const ImageView& left, const ImageView& right, const DisparityImage& coarse) {
  CheckInputImage(left, "left");
  CheckInputImage(right, "right");
  CheckSameShape(left, right, "left", "right");
  if (coarse.width() != left.width || coarse.height() != left.height || coarse.channels() != 1)
    throw InvalidArgument("RefineDisparity: the coarse disparity must be " + std::to_string(left.width) + "x" +
                          std::to_string(left.height) + "x1");
}

}  // namespace

DisparityImage RefineDisparity(const ImageView& left, const ImageView& right, const DisparityImage& coarse,
                               const RefinerOptions& options, RefinerStats* stats) {
  options.Check();
  CheckRefineInputs(left, right, coarse);
  const CensusPattern pattern = NamedCensus(options.pattern);
  const int w = left.width, h = left.height, r = options.radius, n = 2 * r + 1, a = options.window / 2;
  const int bits = static_cast<int>(pattern.pairs.size());
  const int ry = pattern.radius_y();
  GreyRowRing gl(left, ry), gr(right, ry);
  std::vector<const std::uint16_t*> win;
  std::vector<std::uint16_t> scratch;
  std::vector<std::uint64_t> cl(static_cast<std::size_t>(w)), cr(static_cast<std::size_t>(w));
  // Ring of 2a+1 horizontally aggregated cost rows: n costs per pixel, plus
  // the count of contributing (finite-plane) pixels.
  const std::size_t ring = static_cast<std::size_t>(2 * a + 1);
  std::vector<std::vector<std::int64_t>> hsum(ring, std::vector<std::int64_t>(static_cast<std::size_t>(w) * n));
  std::vector<std::vector<std::int32_t>> hcnt(ring, std::vector<std::int32_t>(static_cast<std::size_t>(w)));
  std::vector<std::int64_t> cost(static_cast<std::size_t>(w) * n);
  std::vector<std::int32_t> valid(static_cast<std::size_t>(w));
  std::vector<std::int64_t> acc(static_cast<std::size_t>(n));
  DisparityImage out = coarse;
  RefinerStats st;

  auto cost_row = [&](int y) {
    gl.Window(y, &win);
    CensusRow(win.data(), w, pattern, cl.data(), &scratch);
    gr.Window(y, &win);
    CensusRow(win.data(), w, pattern, cr.data(), &scratch);
    const float* d = coarse.row(y);
    for (int x = 0; x < w; ++x) {
      std::int64_t* c = cost.data() + static_cast<std::size_t>(x) * n;
      const PixelPlane p = SplitDisparity(d[x]);
      const bool ok = SearchInside(p, x, r, w);
      valid[static_cast<std::size_t>(x)] = ok;
      if (!ok) {
        std::fill(c, c + n, 0);
        continue;
      }
      // Integer costs at disparities base - r .. base + r + 1, interpolated
      // to the plane-relative offsets d0 + delta.
      auto hamming = [&](std::int64_t k) -> std::int64_t {
        return Popcount(cl[static_cast<std::size_t>(x)] ^ cr[static_cast<std::size_t>(x - k)]);
      };
      std::int64_t prev = hamming(p.base - r);
      for (int i = 0; i < n; ++i) {
        const std::int64_t next = hamming(p.base - r + i + 1);
        c[i] = (kFracOne - p.frac) * prev + p.frac * next;
        prev = next;
      }
    }
    // Horizontal box sums (window 2a+1, clipped at the borders).
    const std::size_t slot = static_cast<std::size_t>(y) % ring;
    std::int64_t* hs = hsum[slot].data();
    std::int32_t* hc = hcnt[slot].data();
    for (int x = 0; x < w; ++x) {
      std::int64_t* o = hs + static_cast<std::size_t>(x) * n;
      std::fill(o, o + n, 0);
      std::int32_t cnt = 0;
      for (int xx = std::max(0, x - a); xx <= std::min(w - 1, x + a); ++xx) {
        if (!valid[static_cast<std::size_t>(xx)]) continue;
        ++cnt;
        const std::int64_t* c = cost.data() + static_cast<std::size_t>(xx) * n;
        for (int i = 0; i < n; ++i) o[i] += c[i];
      }
      hc[x] = cnt;
    }
  };

  int next_cost_row = 0;
  for (int y = 0; y < h; ++y) {
    while (next_cost_row <= std::min(h - 1, y + a)) cost_row(next_cost_row++);
    const float* d = coarse.row(y);
    float* o = out.row(y);
    const int y_lo = std::max(0, y - a), y_hi = std::min(h - 1, y + a);
    for (int x = 0; x < w; ++x) {
      if (!std::isfinite(d[x])) continue;
      ++st.pixels;
      if (!SearchInside(SplitDisparity(d[x]), x, r, w)) {
        ++st.outside;
        continue;
      }
      std::fill(acc.begin(), acc.end(), 0);
      std::int64_t count = 0;
      for (int yy = y_lo; yy <= y_hi; ++yy) {
        const std::size_t slot = static_cast<std::size_t>(yy) % ring;
        const std::int64_t* hs = hsum[slot].data() + static_cast<std::size_t>(x) * n;
        for (int i = 0; i < n; ++i) acc[static_cast<std::size_t>(i)] += hs[i];
        count += hcnt[slot][static_cast<std::size_t>(x)];
      }
      const Decision dec = Decide(acc.data(), r, count, bits, d[x], options);
      o[x] = static_cast<float>(dec.d);
      if (dec.kind == 0) ++st.refined;
      else if (dec.kind == 1) ++st.at_edge;
      else ++st.ambiguous;
    }
  }
  if (stats) *stats = st;
  return out;
}

DisparityImage RefineDisparityReference(const ImageView& left, const ImageView& right, const DisparityImage& coarse,
                                        const RefinerOptions& options) {
  options.Check();
  CheckRefineInputs(left, right, coarse);
  const CensusPattern pattern = NamedCensus(options.pattern);
  const Image<std::uint16_t> gl = ToGrey16(left), gr = ToGrey16(right);
  const int w = left.width, h = left.height, r = options.radius, n = 2 * r + 1, a = options.window / 2;
  const int bits = static_cast<int>(pattern.pairs.size());
  auto cost = [&](int x, int y, int i) -> std::int64_t {
    const PixelPlane p = SplitDisparity(coarse.at(x, y));
    auto hamming = [&](std::int64_t k) -> std::int64_t {
      return Popcount(CensusPixelReference(gl, x, y, pattern) ^
                      CensusPixelReference(gr, static_cast<int>(x - k), y, pattern));
    };
    return (kFracOne - p.frac) * hamming(p.base - r + i) + p.frac * hamming(p.base - r + i + 1);
  };
  DisparityImage out = coarse;
  std::vector<std::int64_t> acc(static_cast<std::size_t>(n));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!SearchInside(SplitDisparity(coarse.at(x, y)), x, r, w)) continue;
      std::fill(acc.begin(), acc.end(), 0);
      std::int64_t count = 0;
      for (int yy = std::max(0, y - a); yy <= std::min(h - 1, y + a); ++yy)
        for (int xx = std::max(0, x - a); xx <= std::min(w - 1, x + a); ++xx) {
          if (!SearchInside(SplitDisparity(coarse.at(xx, yy)), xx, r, w)) continue;
          ++count;
          for (int i = 0; i < n; ++i) acc[static_cast<std::size_t>(i)] += cost(xx, yy, i);
        }
      out.at(x, y) = static_cast<float>(Decide(acc.data(), r, count, bits, coarse.at(x, y), options).d);
    }
  return out;
}

}  // namespace segstereo
