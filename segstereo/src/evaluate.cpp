#include "segstereo/evaluate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace segstereo {

void EvalOptions::Check() const {
  if (!std::isfinite(scale) || scale <= 0.0 || scale > 1e3)
    throw InvalidArgument("EvalOptions.scale must be finite and in (0, 1000], got " + std::to_string(scale));
}

namespace {

void RequireFloat1(const ImageView& v, const char* what) {
  if (v.type != PixelType::kF32 || v.channels != 1)
    throw TypeMismatch(std::string("Evaluate: ") + what + " is " + v.Describe() + "; allowed: float32 with 1 channel");
  if (v.empty()) throw InvalidArgument(std::string("Evaluate: ") + what + " is empty; width and height must be at least 1");
}

void RequireSameSize(const ImageView& a, const ImageView& b, const char* what_a, const char* what_b) {
  if (a.width != b.width || a.height != b.height)
    throw InvalidArgument(std::string("Evaluate: ") + what_a + " (" + std::to_string(a.width) + "x" +
                          std::to_string(a.height) + ") and " + what_b + " (" + std::to_string(b.width) + "x" +
                          std::to_string(b.height) + ") must have the same size");
}

// Lower nearest rank: the k-th smallest of n values, k = ceil(p * n / 100),
// computed in integers so that no floating-point rounding of p * n can move it.
std::size_t QuantileRank(int percent, std::size_t n) {
  return (static_cast<std::size_t>(percent) * n + 99) / 100;  // 1-based
}

// Only 255 is evaluated, so a mask in another convention (0/1, or
// interpolated values) would silently evaluate too little or nothing.
void CheckMaskValues(const ImageView& mask) {
  std::array<std::int64_t, 256> count{};
  for (int y = 0; y < mask.height; ++y) {
    const std::uint8_t* row = mask.row<std::uint8_t>(y);
    for (int x = 0; x < mask.width; ++x) ++count[row[x]];
  }
  std::string found;
  int listed = 0, other = 0;
  for (std::size_t v = 0; v < count.size(); ++v) {
    const std::int64_t c = count[v];
    if (v == 0 || v == 128 || v == 255 || c == 0) continue;
    if (listed < 8) {
      found += (listed ? ", " : "") + std::to_string(v) + " (" + std::to_string(c) + (c == 1 ? " pixel)" : " pixels)");
      ++listed;
    } else {
      ++other;
    }
  }
  if (listed == 0) return;
  if (other) found += " and " + std::to_string(other) + " other values";
  throw InvalidArgument("Evaluate: mask holds " + found +
                        "; allowed: 255 = evaluate, 0 or 128 = skip (Middlebury's mask0nocc: 0 no gt, 128 "
                        "occluded); scale a 0/1 mask by 255 (Python: or pass a bool mask)");
}

}  // namespace

EvalResult Evaluate(const ImageView& disparity, const ImageView& gt, const ImageView& mask,
                    const EvalOptions& options) {
  options.Check();
  RequireFloat1(disparity, "disparity");
  RequireFloat1(gt, "gt");
  RequireSameSize(disparity, gt, "disparity", "gt");
  const bool has_mask = mask.data != nullptr || mask.width != 0 || mask.height != 0;
  if (has_mask) {
    if (mask.type != PixelType::kU8 || mask.channels != 1)
      throw TypeMismatch("Evaluate: mask is " + mask.Describe() + "; allowed: uint8 with 1 channel (255 = evaluate)");
    if (mask.empty()) throw InvalidArgument("Evaluate: mask is empty");
    RequireSameSize(disparity, mask, "disparity", "mask");
    CheckMaskValues(mask);
  }
  const double factor = options.full_resolution_units ? 1.0 / options.scale : 1.0;

  std::int64_t n = 0, n_invalid = 0, bad05 = 0, bad1 = 0, bad2 = 0, bad4 = 0, d1 = 0;
  double sum = 0.0, sum_sq = 0.0;
  std::vector<double> errors;
  errors.reserve(disparity.pixel_count());
  for (int y = 0; y < disparity.height; ++y) {
    const float* d_row = disparity.row<float>(y);
    const float* g_row = gt.row<float>(y);
    const std::uint8_t* m_row = has_mask ? mask.row<std::uint8_t>(y) : nullptr;
    for (int x = 0; x < disparity.width; ++x) {
      const double g = g_row[x];
      if (!std::isfinite(g) || (m_row && m_row[x] != 255)) continue;
      ++n;
      const double d = d_row[x];
      if (!std::isfinite(d)) {
        // An invalid prediction is bad at every threshold and for D1.
        ++n_invalid;
        ++bad05, ++bad1, ++bad2, ++bad4, ++d1;
        continue;
      }
      const double raw = std::abs(d - g);
      const double e = raw * factor;
      bad05 += e > 0.5;
      bad1 += e > 1.0;
      bad2 += e > 2.0;
      bad4 += e > 4.0;
      d1 += e > 3.0 && raw > 0.05 * std::abs(g);
      sum += e;
      sum_sq += e * e;
      errors.push_back(e);
    }
  }

  EvalResult r;
  r.n = n;
  r.n_valid = n - n_invalid;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto percent = [&](std::int64_t count) { return n > 0 ? 100.0 * static_cast<double>(count) / static_cast<double>(n) : nan; };
  r.bad0_5 = percent(bad05);
  r.bad1_0 = percent(bad1);
  r.bad2_0 = percent(bad2);
  r.bad4_0 = percent(bad4);
  r.invalid = percent(n_invalid);
  r.density = percent(r.n_valid);
  r.d1 = percent(d1);
  if (r.n_valid > 0) {
    const double nv = static_cast<double>(r.n_valid);
    r.avgerr = sum / nv;
    r.rms = std::sqrt(sum_sq / nv);
    // Increasing ranks: each nth_element only needs the part above the last one.
    std::size_t lo = 0;
    double* out[] = {&r.a50, &r.a90, &r.a95, &r.a99};
    const int percents[] = {50, 90, 95, 99};
    for (int i = 0; i < 4; ++i) {
      const std::size_t k = QuantileRank(percents[i], errors.size()) - 1;
      std::nth_element(errors.begin() + static_cast<std::ptrdiff_t>(lo), errors.begin() + static_cast<std::ptrdiff_t>(k),
                       errors.end());
      *out[i] = errors[k];
      lo = k;
    }
  } else {
    r.avgerr = r.rms = r.a50 = r.a90 = r.a95 = r.a99 = nan;
  }
  return r;
}

}  // namespace segstereo
