// Synthetic scenes: procedural textures, sensor model and scene bookkeeping.
#include <algorithm>
#include <cmath>

#include "synth_internal.hpp"

namespace segstereo::synth_detail {

double WeakField::WeakAt(double x, double y) const {
  if (threshold == -HUGE_VAL) return 0.0;
  if (threshold == HUGE_VAL) return 1.0;
  // The field spans about +-1.5 over a few tenths of the image: a 0.1 band
  // makes a soft patch border of a few percent of the image size.
  const double t = std::min(1.0, std::max(0.0, (Value(x, y) - (threshold - 0.05)) * 10.0));
  return 1.0 - t * t * (3.0 - 2.0 * t);  // SmoothStep(threshold - 0.05, threshold + 0.05, value)
}

void Shade(const Layout& layout, const Surface& s, double x, double y, float rgb[3]) {
  const Texture& t = s.texture;
  float smooth = 0.0f, step = 0.0f;
  for (const NoiseLayer& l : t.octaves) {
    const float n = EvalLayer(l, x, y);
    smooth += l.amplitude * n;
    // min/max rather than std::clamp: compiles to branch-free minss/maxss.
    const float u = std::min(1.0f, std::max(-1.0f, n * l.inv_edge));
    step += l.amplitude * (u * (1.5f - 0.5f * u * u));  // smooth step from -1 to 1
  }
  // The step octaves are +-1 almost everywhere, the smooth ones about +-0.4:
  // scale so both parts have similar amplitudes.
  const float f = (1.0f - t.step_mix) * smooth + 0.4f * t.step_mix * step;
  float pattern = f;
  switch (t.kind) {
    case TextureKind::kNoise:
      break;
    case TextureKind::kStripes: {
      // Warped by the fBm so stripes meander instead of repeating exactly.
      const double phase = t.stripe_kx * x + t.stripe_ky * y + t.stripe_phase + t.warp * f;
      pattern = 0.6f * static_cast<float>(DetSin(phase)) + 0.4f * f;
      break;
    }
    case TextureKind::kBlobs: {
      const double b = EvalLayer(t.pattern, x, y);
      pattern = 0.6f * static_cast<float>(2.0 * SmoothStep(-0.15, 0.15, b) - 1.0) + 0.4f * f;
      break;
    }
  }
  const double weak = layout.weak.WeakAt(x, y);
  const float contrast = t.contrast * static_cast<float>(1.0 - weak * (1.0 - layout.weak.weak_contrast));
  const float m = 0.5f + 0.5f * static_cast<float>(Clamp(EvalLayer(t.colour_field, x, y), -1.0, 1.0));
  const float lum = 1.0f + contrast * pattern;
  for (int c = 0; c < 3; ++c) rgb[c] = (t.colour_a[c] + (t.colour_b[c] - t.colour_a[c]) * m) * lum;
}

void WritePixel(const Layout& layout, int view, int x, int y, const float rgb[3], std::uint8_t* out) {
  float v[3] = {rgb[0], rgb[1], rgb[2]};
  const int nc = layout.channels;
  if (nc == 1) v[0] = 0.299f * rgb[0] + 0.587f * rgb[1] + 0.114f * rgb[2];
  // Counter-based noise: one hash per (pixel, view, channel), so the value
  // does not depend on the order or thread in which pixels are rendered.
  const std::uint64_t pixel =
      (static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(layout.width) + static_cast<std::uint64_t>(x)) * 8u +
      static_cast<std::uint64_t>(view) * 4u;
  for (int c = 0; c < nc; ++c) {
    double val = v[c];
    if (view == 1) val = layout.right_gain * val + layout.right_bias;
    if (layout.noise_sigma > 0.0) {
      // Irwin-Hall sum of four uniforms, scaled to unit variance: close to a
      // Gaussian (kurtosis 2.7 instead of 3, tails end at +-3.46 sigma) from
      // one 64-bit hash, no libm.
      const std::uint64_t h = SplitMix64(layout.noise_seed ^ (pixel + static_cast<std::uint64_t>(c)));
      const double s = static_cast<double>(h & 0xFFFFu) + static_cast<double>((h >> 16) & 0xFFFFu) +
                       static_cast<double>((h >> 32) & 0xFFFFu) + static_cast<double>(h >> 48);
      const double g = ((s + 2.0) * (1.0 / 65536.0) - 2.0) * 1.7320508075688772;
      val += layout.noise_sigma * g;
    }
    val = std::floor(val + 0.5);
    out[c] = static_cast<std::uint8_t>(Clamp(val, 0.0, 255.0));
  }
}

void FinishScene(const Layout& layout, int ndisp_margin, SynthScene& scene) {
  float max_gt = 0.0f;
  for (std::size_t i = 0; i < scene.gt.size(); ++i) max_gt = std::max(max_gt, scene.gt.data()[i]);
  for (std::size_t i = 0; i < scene.gt_right.size(); ++i) max_gt = std::max(max_gt, scene.gt_right.data()[i]);
  scene.ndisp = static_cast<int>(std::ceil(static_cast<double>(max_gt))) + ndisp_margin;
  scene.surfaces.clear();
  for (const Surface& s : layout.surfaces) {
    SynthSurface d;
    d.shape = s.shape_name;
    d.a = s.plane.a;
    d.b = s.plane.b;
    d.c = s.plane.c;
    d.texture = s.texture.kind == TextureKind::kNoise ? "noise"
                : s.texture.kind == TextureKind::kStripes ? "stripes"
                                                          : "blobs";
    scene.surfaces.push_back(d);
  }
}

}  // namespace segstereo::synth_detail
