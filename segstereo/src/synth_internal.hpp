// Internals of the synthetic scene generator (synth.hpp), shared by the fast
// renderer (synth.cpp), its oracle (synth_reference.cpp) and the tests.
//
// Determinism across machines: only IEEE basic operations, sqrt and floor are
// used on values that reach the output (no std::sin/exp/pow, whose last bits
// differ between libm versions); the sources are compiled with
// -ffp-contract=off so no compiler fuses a*b+c differently.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "segstereo/synth.hpp"

namespace segstereo::synth_detail {

// ---------------------------------------------------------------- random numbers

constexpr std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A small counter-based generator. Each independent stream (the background,
// object i, the weak-texture field, ...) is keyed by (seed, stream, index), so
// changing the image size (and with it the number of texture octaves) never
// shifts the draws of anything else: the same seed gives the same scene at
// every resolution.
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream, std::uint64_t index)
      : state_(SplitMix64(SplitMix64(SplitMix64(seed) ^ stream) ^ index)) {}
  std::uint64_t Next() {
    state_ += 0x9E3779B97F4A7C15ull;
    return SplitMix64(state_);
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  std::uint32_t U32() { return static_cast<std::uint32_t>(Next() >> 32); }

 private:
  std::uint64_t state_;
};

// ---------------------------------------------------------------- deterministic math

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 6.28318530717958647692;

// sin(x) to about 6e-8 from basic operations only (libm's sin is not
// bit-identical across machines). Argument reduction loses accuracy for
// |x| >> 1e6, irrelevant for texture phases.
inline double DetSin(double x) {
  const double k = std::floor(x * (1.0 / kTwoPi) + 0.5);
  double r = x - k * kTwoPi;  // [-pi, pi]
  if (r > 0.5 * kPi) r = kPi - r;
  else if (r < -0.5 * kPi) r = -kPi - r;  // [-pi/2, pi/2]
  const double r2 = r * r;
  return r * (1.0 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 + r2 * (-1.0 / 39916800))))));
}
inline double DetCos(double x) { return DetSin(x + 0.5 * kPi); }

inline double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
inline double SmoothStep(double e0, double e1, double v) {
  const double t = Clamp((v - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Position of sample i of n along a pixel axis, relative to the pixel centre:
// the centres of n equal sub-intervals of [-0.5, 0.5].
inline double SampleOffset(int i, int n) { return (i + 0.5) / n - 0.5; }

// ---------------------------------------------------------------- geometry

// d = a*x + b*y + c in left-image coordinates.
struct Plane {
  double a = 0.0, b = 0.0, c = 0.0;
  double At(double x, double y) const { return a * x + b * y + c; }
  // The left x of the surface point that the right view sees at (xr, y):
  // the solution of x - d(x, y) = xr (unique because a < 1).
  double LeftX(double xr, double y) const { return (xr + b * y + c) / (1.0 - a); }
};

struct Interval {
  double x0, x1;  // [x0, x1)
};

enum class ShapeKind { kEverything, kEllipse, kPolygon };

// A region of the left image. Ellipses and polygons (even-odd rule).
struct Shape {
  ShapeKind kind = ShapeKind::kEverything;
  // Ellipse: centre, semi-axes, rotation (cos, sin), and the row quadratic
  // qa*dx^2 + qb*dy*dx + qc*dy^2 - 1 < 0.
  double cx = 0, cy = 0, ra = 1, rb = 1, cos_t = 1, sin_t = 0;
  double qa = 1, qb = 0, qc = 1;
  // Polygon vertices in order.
  std::vector<double> px, py;
  // Bounding box (kEverything: infinite).
  double x_min = -HUGE_VAL, x_max = HUGE_VAL, y_min = -HUGE_VAL, y_max = HUGE_VAL;

  // Appends the sorted, disjoint x-intervals of row y inside the region,
  // clipped to [lo, hi]. Scanline form used by the renderer.
  void RowIntervals(double y, double lo, double hi, std::vector<Interval>& out) const;
  // Point-in-region test written independently of RowIntervals (the oracle's).
  bool Contains(double x, double y) const;
};

Shape MakeEllipse(double cx, double cy, double ra, double rb, double angle);
Shape MakePolygon(std::vector<double> px, std::vector<double> py);

// ---------------------------------------------------------------- texture

// One octave of gradient noise: lattice coordinates u = m00*x + m01*y + ox,
// v = m10*x + m11*y + oy (a rotation scaled by 1/wavelength, and an offset).
struct NoiseLayer {
  double m00 = 1, m01 = 0, m10 = 0, m11 = 1, ox = 0, oy = 0;
  float amplitude = 1.0f;
  // Half-width, in noise units, of the band where the octave's step version
  // (a sign of the noise, see Texture::step_mix) goes from -1 to +1: set so
  // the step edge is about a pixel or two wide at every octave.
  float edge = 1.0f;
  float inv_edge = 1.0f;  // 1 / edge: a division per octave showed in profiles
  std::uint32_t seed = 0;
};

// Lattice hash of the gradient noise: a fixed permutation of 4096 entries
// (Perlin's construction), built at compile time, so the noise repeats after
// 4096 lattice cells (10,000 px at the finest default octave; the octaves'
// different periods and rotations hide it). Table lookups in L1 are about
// twice as fast as an integer hash per lattice corner, and the renderer
// spends most of its time here.
namespace noise_table {
constexpr std::uint32_t kSize = 4096, kMask = kSize - 1;
struct Table {
  std::uint16_t p[2 * kSize];  // doubled so p[p[x] + y] needs no second mask
};
constexpr Table Make() {
  Table t{};
  for (std::uint32_t i = 0; i < kSize; ++i) t.p[i] = static_cast<std::uint16_t>(i);
  std::uint64_t s = 0x5E65731E4E0153ull;  // fixed: the table is part of the scene model
  for (std::uint32_t i = kSize - 1; i > 0; --i) {  // Fisher-Yates
    s = SplitMix64(s);
    const auto j = static_cast<std::uint32_t>(s % (i + 1));
    const std::uint16_t tmp = t.p[i];
    t.p[i] = t.p[j];
    t.p[j] = tmp;
  }
  for (std::uint32_t i = 0; i < kSize; ++i) t.p[kSize + i] = t.p[i];
  return t;
}
inline constexpr Table kPerm = Make();
// Eight unit gradients at 22.5 + k*45 degrees: none along the axes, so the
// noise has no preferred horizontal/vertical structure.
constexpr float kGradX[8] = {0.92387953f, 0.38268343f, -0.38268343f, -0.92387953f,
                             -0.92387953f, -0.38268343f, 0.38268343f, 0.92387953f};
constexpr float kGradY[8] = {0.38268343f, 0.92387953f, 0.92387953f, 0.38268343f,
                             -0.38268343f, -0.92387953f, -0.92387953f, -0.38268343f};
inline float Grad(std::uint32_t h, float dx, float dy) { return kGradX[h & 7u] * dx + kGradY[h & 7u] * dy; }
inline float Fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
}  // namespace noise_table

// Gradient (Perlin) noise in [-1, 1], zero mean. `seed` shifts the lattice
// in the hash (12 bits per axis); layers also differ by their offsets.
inline float GradientNoise(double u, double v, std::uint32_t seed) {
  using namespace noise_table;
  const double fu = std::floor(u), fv = std::floor(v);
  const auto tx = static_cast<float>(u - fu), ty = static_cast<float>(v - fv);
  const std::uint32_t x0 = (static_cast<std::uint32_t>(static_cast<std::int32_t>(fu)) + seed) & kMask;
  const std::uint32_t y0 = (static_cast<std::uint32_t>(static_cast<std::int32_t>(fv)) + (seed >> 12)) & kMask;
  const std::uint32_t x1 = (x0 + 1) & kMask, y1 = (y0 + 1) & kMask;
  const std::uint32_t a0 = kPerm.p[x0], a1 = kPerm.p[x1];
  const float n00 = Grad(kPerm.p[a0 + y0], tx, ty);
  const float n10 = Grad(kPerm.p[a1 + y0], tx - 1.0f, ty);
  const float n01 = Grad(kPerm.p[a0 + y1], tx, ty - 1.0f);
  const float n11 = Grad(kPerm.p[a1 + y1], tx - 1.0f, ty - 1.0f);
  const float sx = Fade(tx), sy = Fade(ty);
  const float a = n00 + sx * (n10 - n00), b = n01 + sx * (n11 - n01);
  // 2-D Perlin noise with unit gradients stays within +-sqrt(1/2).
  return 1.41421356f * (a + sy * (b - a));
}
inline float EvalLayer(const NoiseLayer& l, double x, double y) {
  return GradientNoise(l.m00 * x + l.m01 * y + l.ox, l.m10 * x + l.m11 * y + l.oy, l.seed);
}
// A layer of the given wavelength (pixels) and orientation, random offset.
NoiseLayer MakeLayer(double wavelength, double angle, float amplitude, Rng& rng);

enum class TextureKind { kNoise, kStripes, kBlobs };

struct Texture {
  TextureKind kind = TextureKind::kNoise;
  std::vector<NoiseLayer> octaves;  // fBm, amplitudes already normalised
  // Share of the "step" fBm: each octave's noise pushed through a steep
  // smooth step, so patches of every size have sharp (band-limited) edges,
  // like the occluding-patch structure of natural images; the rest is the
  // plain smooth fBm. [0, 1].
  float step_mix = 0.5f;
  float contrast = 0.3f;            // relative luminance modulation
  float colour_a[3] = {128, 128, 128};  // grey levels
  float colour_b[3] = {128, 128, 128};
  NoiseLayer colour_field;  // mixes colour_a and colour_b
  NoiseLayer pattern;       // blobs: the blob field
  // Stripes: phase = stripe_kx*x + stripe_ky*y + stripe_phase + warp*fbm (radians).
  double stripe_kx = 0, stripe_ky = 0, stripe_phase = 0, warp = 0;
};

// The low-frequency field marking weakly textured patches (left coordinates
// of the surface point, shared by every surface).
struct WeakField {
  NoiseLayer l0, l1;
  double threshold = -HUGE_VAL;  // weak where the field is below
  float weak_contrast = 1.0f;    // contrast multiplier inside
  double Value(double x, double y) const { return EvalLayer(l0, x, y) + EvalLayer(l1, x, y); }
  // 1 inside a weak patch, 0 outside, smooth in between.
  double WeakAt(double x, double y) const;
};

// ---------------------------------------------------------------- scene

struct Surface {
  Shape shape;
  Plane plane;
  Texture texture;
  const char* shape_name = "background";
};

struct Layout {
  int width = 0, height = 0, channels = 3;
  int aa_samples = 1;
  double min_d = 0, max_d = 0;
  std::vector<Surface> surfaces;  // 0 = background
  WeakField weak;
  double noise_sigma = 0;
  double right_gain = 1, right_bias = 0;
  std::uint64_t noise_seed = 0;
};

// Builds the scene geometry and textures (options must be Check()ed).
Layout MakeLayout(const SynthOptions& options);

// Linear colour (grey levels, RGB) of surface s at left coordinates (x, y).
void Shade(const Layout& layout, const Surface& s, double x, double y, float rgb[3]);

// Turns a rendered colour into the output samples of pixel (x, y) of a view
// (0 left, 1 right): luma for grey, right gain/bias, sensor noise, rounding.
void WritePixel(const Layout& layout, int view, int x, int y, const float rgb[3], std::uint8_t* out);

// Fills ndisp and the surfaces description of a rendered scene.
void FinishScene(const Layout& layout, int ndisp_margin, SynthScene& scene);

// The oracle: the same scene model evaluated per pixel by brute force
// (point-in-region for every surface at every sample, no scanline envelope).
SynthScene RenderSynthSceneReference(const SynthOptions& options);

}  // namespace segstereo::synth_detail
