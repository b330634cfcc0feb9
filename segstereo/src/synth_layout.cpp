// Synthetic scenes: option checking, region shapes and the scene layout
// (which surfaces, where, at what disparity, with which texture).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "synth_internal.hpp"

namespace segstereo {

namespace {

[[noreturn]] void Bad(const char* field, const std::string& what) {
  throw InvalidArgument(std::string("SynthOptions.") + field + ": " + what);
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// NaN fails every comparison, so "!(lo <= v && v <= hi)" also rejects it.
void CheckRange(const char* field, double v, double lo, double hi) {
  if (!(lo <= v && v <= hi))
    Bad(field, Num(v) + " is out of range; allowed: [" + Num(lo) + ", " + Num(hi) + "]");
}

}  // namespace

void SynthOptions::Check() const {
  if (width < kMinSize)
    Bad("width", std::to_string(width) + " is too small; allowed: >= " + std::to_string(kMinSize) + " pixels");
  if (height < kMinSize)
    Bad("height", std::to_string(height) + " is too small; allowed: >= " + std::to_string(kMinSize) + " pixels");
  if (num_objects < 0) Bad("num_objects", std::to_string(num_objects) + " is negative; allowed: >= 0");
  if (std::isnan(min_disparity)) Bad("min_disparity", "is NaN; allowed: >= 0, or negative for the fraction");
  if (std::isnan(max_disparity)) Bad("max_disparity", "is NaN; allowed: > 0, or negative for the fraction");
  CheckRange("min_disparity_fraction", min_disparity_fraction, 0.0, 1.0);
  CheckRange("max_disparity_fraction", max_disparity_fraction, 0.0, 1.0);
  const double lo = ResolvedMinDisparity(), hi = ResolvedMaxDisparity();
  if (!(hi <= width))
    Bad("max_disparity", Num(hi) + " px exceeds the width " + std::to_string(width) + "; allowed: <= width");
  if (!(lo < hi))
    Bad(min_disparity >= 0 ? "min_disparity" : "min_disparity_fraction",
        "the resolved range [" + Num(lo) + ", " + Num(hi) + "] px is empty; allowed: min < max");
  CheckRange("slanted_fraction", slanted_fraction, 0.0, 1.0);
  CheckRange("max_slant", max_slant, 0.0, 0.5);
  CheckRange("noise_sigma", noise_sigma, 0.0, 64.0);
  if (aa_samples < 1 || aa_samples > 16)
    Bad("aa_samples", std::to_string(aa_samples) + " is out of range; allowed: [1, 16]");
  if (channels != 1 && channels != 3)
    Bad("channels", std::to_string(channels) + " is not supported; allowed: 1 (grey) or 3 (RGB)");
  CheckRange("texture_contrast", texture_contrast, 0.0, 1.0);
  CheckRange("texture_min_wavelength", texture_min_wavelength, 1.0, 1e6);
  if (!(texture_max_wavelength_fraction > 0.0 && texture_max_wavelength_fraction <= 4.0))
    Bad("texture_max_wavelength_fraction",
        Num(texture_max_wavelength_fraction) + " is out of range; allowed: (0, 4]");
  if (!(texture_persistence > 0.0 && texture_persistence <= 1.0))
    Bad("texture_persistence", Num(texture_persistence) + " is out of range; allowed: (0, 1]");
  CheckRange("weak_texture_fraction", weak_texture_fraction, 0.0, 1.0);
  CheckRange("weak_texture_contrast", weak_texture_contrast, 0.0, 1.0);
  CheckRange("colour_variation", colour_variation, 0.0, 1.0);
  if (!(right_gain > 0.0 && right_gain <= 4.0))
    Bad("right_gain", Num(right_gain) + " is out of range; allowed: (0, 4]");
  CheckRange("right_bias", right_bias, -255.0, 255.0);
  if (ndisp_margin < 1 || ndisp_margin > 1000000)
    Bad("ndisp_margin", std::to_string(ndisp_margin) + " is out of range; allowed: [1, 1000000]");
  if (threads < 0 || threads > kMaxThreads)
    Bad("threads", std::to_string(threads) + " is out of range; allowed: [0, " + std::to_string(kMaxThreads) +
                       "] (0 = all cores)");
}

double SynthOptions::ResolvedMinDisparity() const {
  return min_disparity >= 0.0 ? min_disparity : min_disparity_fraction * width;
}
double SynthOptions::ResolvedMaxDisparity() const {
  return max_disparity >= 0.0 ? max_disparity : max_disparity_fraction * width;
}

namespace synth_detail {

// ---------------------------------------------------------------- shapes

Shape MakeEllipse(double cx, double cy, double ra, double rb, double angle) {
  Shape s;
  s.kind = ShapeKind::kEllipse;
  s.cx = cx;
  s.cy = cy;
  s.ra = ra;
  s.rb = rb;
  s.cos_t = DetCos(angle);
  s.sin_t = DetSin(angle);
  const double c = s.cos_t, sn = s.sin_t, ia = 1.0 / (ra * ra), ib = 1.0 / (rb * rb);
  // (u/ra)^2 + (v/rb)^2 with u = c*dx + s*dy, v = -s*dx + c*dy, expanded in dx.
  s.qa = c * c * ia + sn * sn * ib;
  s.qb = 2.0 * c * sn * (ia - ib);
  s.qc = sn * sn * ia + c * c * ib;
  const double hx = std::sqrt(ra * ra * c * c + rb * rb * sn * sn);
  const double hy = std::sqrt(ra * ra * sn * sn + rb * rb * c * c);
  s.x_min = cx - hx;
  s.x_max = cx + hx;
  s.y_min = cy - hy;
  s.y_max = cy + hy;
  return s;
}

Shape MakePolygon(std::vector<double> px, std::vector<double> py) {
  Shape s;
  s.kind = ShapeKind::kPolygon;
  s.x_min = *std::min_element(px.begin(), px.end());
  s.x_max = *std::max_element(px.begin(), px.end());
  s.y_min = *std::min_element(py.begin(), py.end());
  s.y_max = *std::max_element(py.begin(), py.end());
  s.px = std::move(px);
  s.py = std::move(py);
  return s;
}

void Shape::RowIntervals(double y, double lo, double hi, std::vector<Interval>& out) const {
  auto emit = [&](double a, double b) {
    a = std::max(a, lo);
    b = std::min(b, hi);
    if (a < b) out.push_back({a, b});
  };
  switch (kind) {
    case ShapeKind::kEverything:
      emit(lo, hi);
      return;
    case ShapeKind::kEllipse: {
      const double dy = y - cy;
      // qa*dx^2 + (qb*dy)*dx + (qc*dy^2 - 1) < 0 between the roots.
      const double b = qb * dy, c = qc * dy * dy - 1.0;
      const double disc = b * b - 4.0 * qa * c;
      if (!(disc > 0.0)) return;
      const double r = std::sqrt(disc);
      emit(cx + (-b - r) / (2.0 * qa), cx + (-b + r) / (2.0 * qa));
      return;
    }
    case ShapeKind::kPolygon: {
      // Crossings of the row with the edges (half-open in y so that a vertex
      // on the row counts once), paired left to right: the even-odd rule.
      double xs_small[32];
      std::vector<double> xs_big;
      double* xs = xs_small;
      const std::size_t n = px.size();
      if (n > 32) {
        xs_big.resize(n);
        xs = xs_big.data();
      }
      std::size_t m = 0;
      for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        if ((py[i] > y) != (py[j] > y)) xs[m++] = px[i] + (y - py[i]) * (px[j] - px[i]) / (py[j] - py[i]);
      }
      std::sort(xs, xs + m);
      for (std::size_t k = 0; k + 1 < m; k += 2) emit(xs[k], xs[k + 1]);
      return;
    }
  }
}

bool Shape::Contains(double x, double y) const {
  switch (kind) {
    case ShapeKind::kEverything:
      return true;
    case ShapeKind::kEllipse: {
      const double dx = x - cx, dy = y - cy;
      const double u = (cos_t * dx + sin_t * dy) / ra, v = (-sin_t * dx + cos_t * dy) / rb;
      return u * u + v * v < 1.0;
    }
    case ShapeKind::kPolygon: {
      // Crossing-number test: count edges crossed by the ray to +x.
      bool inside = false;
      const std::size_t n = px.size();
      for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        if ((py[i] > y) != (py[j] > y) && x < px[i] + (y - py[i]) * (px[j] - px[i]) / (py[j] - py[i]))
          inside = !inside;
      }
      return inside;
    }
  }
  return false;
}

// ---------------------------------------------------------------- textures

NoiseLayer MakeLayer(double wavelength, double angle, float amplitude, Rng& rng) {
  NoiseLayer l;
  const double c = DetCos(angle) / wavelength, s = DetSin(angle) / wavelength;
  l.m00 = c;
  l.m01 = -s;
  l.m10 = s;
  l.m11 = c;
  // Offsets keep different layers' lattices unaligned; bounded so lattice
  // indices stay far from int32 overflow.
  l.ox = rng.Uniform(0.0, 4096.0);
  l.oy = rng.Uniform(0.0, 4096.0);
  l.amplitude = amplitude;
  l.seed = rng.U32();
  return l;
}

namespace {

// Stream ids of the independent random streams (see Rng).
enum Stream : std::uint64_t {
  kStreamBackground = 1,
  kStreamObject = 2,
  kStreamTexture = 3,
  kStreamOctave = 4,
  kStreamWeak = 5,
  kStreamNoise = 6,
};

void HsvToRgb(double h, double s, double v, float rgb[3]) {
  const double h6 = (h - std::floor(h)) * 6.0;
  const int sector = std::min(5, static_cast<int>(h6));
  const double f = h6 - sector;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  rgb[0] = static_cast<float>(255.0 * r);
  rgb[1] = static_cast<float>(255.0 * g);
  rgb[2] = static_cast<float>(255.0 * b);
}

// Texture of surface `index`. Scales are fractions of `scale` (sqrt(W*H)) so
// the texture looks the same at every resolution; the octave list stops at
// the band limit, so a larger image gets finer octaves, never different
// coarse ones (each octave's draws depend on its index only).
Texture MakeTexture(const SynthOptions& o, double scale, std::uint64_t index, bool background) {
  Rng rng(o.seed, kStreamTexture, index);
  Texture t;
  if (background) {
    t.kind = TextureKind::kNoise;
  } else {
    const double k = rng.Uniform();
    t.kind = k < 0.5 ? TextureKind::kNoise : (k < 0.75 ? TextureKind::kStripes : TextureKind::kBlobs);
  }
  t.contrast = static_cast<float>(std::min(1.0, o.texture_contrast * rng.Uniform(0.6, 1.4)));
  t.step_mix = static_cast<float>(rng.Uniform(0.2, 0.8));
  const double hue = rng.Uniform(), sat = rng.Uniform(background ? 0.05 : 0.15, background ? 0.35 : 0.75);
  const double val = rng.Uniform(0.2, 0.8);
  HsvToRgb(hue, sat, val, t.colour_a);
  for (int c = 0; c < 3; ++c) {
    const double f = 1.0 + o.colour_variation * rng.Uniform(-1.0, 1.0);
    t.colour_b[c] = static_cast<float>(Clamp(t.colour_a[c] * f, 0.0, 255.0));
  }
  t.colour_field = MakeLayer(scale * rng.Uniform(0.1, 0.3), rng.Uniform(0.0, kPi), 1.0f, rng);
  const double min_wl = o.texture_min_wavelength;
  // Stripes and blobs have sharper profiles than one noise octave: keep them
  // a few times above the band limit so they do not alias.
  const double stripe_period = std::max(scale * rng.Uniform(0.012, 0.04), 4.0 * min_wl);
  const double stripe_angle = rng.Uniform(0.0, kPi);
  t.stripe_kx = kTwoPi * DetCos(stripe_angle) / stripe_period;
  t.stripe_ky = kTwoPi * DetSin(stripe_angle) / stripe_period;
  t.stripe_phase = rng.Uniform(0.0, kTwoPi);
  t.warp = rng.Uniform(0.5, 2.0);
  t.pattern = MakeLayer(std::max(scale * rng.Uniform(0.02, 0.06), 8.0 * min_wl), rng.Uniform(0.0, kPi), 1.0f, rng);

  // fBm octaves: wavelength halves, amplitude *= persistence. Normalised by
  // the infinite series so the coarse octaves do not depend on how many fine
  // ones the resolution admits.
  const double p = o.texture_persistence;
  const double norm = p < 1.0 ? std::sqrt(1.0 - p * p) : 1.0 / std::sqrt(16.0);
  const double base_angle = rng.Uniform(0.0, kTwoPi);
  double wl = o.texture_max_wavelength_fraction * scale, amp = 1.0;
  // Step edges about max(1.5, 0.6 * band limit) pixels wide: the noise
  // changes by about 4 units per wavelength.
  const double edge_px = std::max(1.5, 0.6 * min_wl);
  for (std::uint64_t k = 0; wl >= min_wl; ++k, wl *= 0.5, amp *= p) {
    Rng orng(o.seed, kStreamOctave, (index << 8) | k);
    // Golden-angle steps between octaves keep lattice axes from lining up.
    NoiseLayer l = MakeLayer(wl, base_angle + 2.39996322972865332 * static_cast<double>(k),
                             static_cast<float>(amp * norm), orng);
    l.edge = static_cast<float>(std::min(1.0, 0.5 * edge_px * 4.0 / wl));
    l.inv_edge = 1.0f / l.edge;
    t.octaves.push_back(l);
  }
  return t;
}

// Bounds of a*x + b*y over a box.
void AffineRange(double a, double b, double x0, double x1, double y0, double y1, double& lo, double& hi) {
  lo = std::min(a * x0, a * x1) + std::min(b * y0, b * y1);
  hi = std::max(a * x0, a * x1) + std::max(b * y0, b * y1);
}

}  // namespace

Layout MakeLayout(const SynthOptions& o) {
  Layout L;
  L.width = o.width;
  L.height = o.height;
  L.channels = o.channels;
  L.aa_samples = o.aa_samples;
  L.noise_sigma = o.noise_sigma;
  L.right_gain = o.right_gain;
  L.right_bias = o.right_bias;
  L.noise_seed = Rng(o.seed, kStreamNoise, 0).Next();
  const double W = o.width, H = o.height;
  const double scale = std::sqrt(W * H);
  const double dmin = o.ResolvedMinDisparity(), dmax = o.ResolvedMaxDisparity(), D = dmax - dmin;
  L.min_d = dmin;
  L.max_d = dmax;
  // Left-coordinate box that either view can see: the left view x in
  // [-0.5, W-0.5], the right view x_left = x_right + d up to W-0.5+dmax.
  const double bx0 = -0.5, bx1 = W - 0.5 + dmax, by0 = -0.5, by1 = H - 0.5;

  // Background: a slanted plane (a floor/wall receding towards the top),
  // within the far 38% of the range; objects use the near 60%.
  {
    Rng rng(o.seed, kStreamBackground, 0);
    Surface bg;
    bg.shape = Shape();
    const double t0 = rng.Uniform(0.0, 0.05), dt = rng.Uniform(0.12, 0.25), tx = rng.Uniform(-0.04, 0.04);
    bg.plane.a = D * tx / W;
    bg.plane.b = D * dt / H;
    double lo, hi;
    AffineRange(bg.plane.a, bg.plane.b, bx0, bx1, by0, by1, lo, hi);
    bg.plane.c = dmin + D * t0 - lo;  // the minimum over the box is dmin + D*t0 >= dmin
    bg.texture = MakeTexture(o, scale, 0, true);
    bg.shape_name = "background";
    L.surfaces.push_back(std::move(bg));
  }
  const double obj_lo = dmin + 0.4 * D, obj_hi = dmax;
  for (int i = 1; i <= o.num_objects; ++i) {
    Rng rng(o.seed, kStreamObject, static_cast<std::uint64_t>(i));
    Surface s;
    const double kind = rng.Uniform();
    // Sizes (half-extent) from 4% to 28% of the scale, small ones more
    // likely; a square of a uniform draw instead of exp/log (libm-free).
    const double u_size = rng.Uniform();
    const double r = scale * (0.04 + 0.24 * u_size * u_size);
    const double aspect = rng.Uniform(0.35, 1.0), angle = rng.Uniform(0.0, kPi);
    const double cx = W * rng.Uniform(-0.05, 1.1), cy = H * rng.Uniform(-0.05, 1.05);
    if (kind < 0.4) {
      s.shape = MakeEllipse(cx, cy, r, r * aspect, angle);
      s.shape_name = "ellipse";
    } else if (kind < 0.7) {
      const double c = DetCos(angle), sn = DetSin(angle), hw = r, hh = r * aspect;
      std::vector<double> px, py;
      const double ux[4] = {-hw, hw, hw, -hw}, uy[4] = {-hh, -hh, hh, hh};
      for (int k = 0; k < 4; ++k) {
        px.push_back(cx + c * ux[k] - sn * uy[k]);
        py.push_back(cy + sn * ux[k] + c * uy[k]);
      }
      s.shape = MakePolygon(std::move(px), std::move(py));
      s.shape_name = "rectangle";
    } else {
      // Star-shaped polygon: vertices ordered by angle around the centre, so it
      // is simple; random radii make it non-convex.
      const int n = 5 + static_cast<int>(rng.Uniform() * 6.0);
      const double c = DetCos(angle), sn = DetSin(angle);
      std::vector<double> px, py;
      for (int k = 0; k < n; ++k) {
        const double phi = kTwoPi * (k + rng.Uniform(-0.3, 0.3)) / n;
        const double rad = r * rng.Uniform(0.45, 1.0);
        const double ux = rad * DetCos(phi), uy = rad * aspect * DetSin(phi);
        px.push_back(cx + c * ux - sn * uy);
        py.push_back(cy + sn * ux + c * uy);
      }
      s.shape = MakePolygon(std::move(px), std::move(py));
      s.shape_name = "polygon";
    }
    // Disparity plane: bounded over the part of the region either view can
    // see, so every visible gt value lies in [obj_lo, obj_hi].
    const double x0 = std::max(s.shape.x_min, bx0), x1 = std::min(s.shape.x_max, bx1);
    const double y0 = std::max(s.shape.y_min, by0), y1 = std::min(s.shape.y_max, by1);
    const double depth = rng.Uniform(), slant_draw = rng.Uniform();
    double a = rng.Uniform(-1.0, 1.0) * o.max_slant, b = rng.Uniform(-1.0, 1.0) * o.max_slant;
    if (slant_draw >= o.slanted_fraction) a = b = 0.0;
    if (x0 < x1 && y0 < y1) {
      const double w = x1 - x0, h = y1 - y0;
      const double half_span = 0.5 * (std::fabs(a) * w + std::fabs(b) * h);
      const double room = 0.5 * (obj_hi - obj_lo);
      if (half_span > room) {  // too steep for the range: flatten, keep the direction
        a *= room / half_span;
        b *= room / half_span;
      }
      const double span = 0.5 * (std::fabs(a) * w + std::fabs(b) * h);
      const double dc = Clamp(obj_lo + (obj_hi - obj_lo) * depth, obj_lo + span, obj_hi - span);
      s.plane.a = a;
      s.plane.b = b;
      s.plane.c = dc - a * 0.5 * (x0 + x1) - b * 0.5 * (y0 + y1);
      // Rounding can leave the extremes an ulp outside; pull c in.
      double lo, hi;
      AffineRange(a, b, x0, x1, y0, y1, lo, hi);
      if (s.plane.c + lo < obj_lo) s.plane.c = obj_lo - lo;
      if (s.plane.c + hi > obj_hi) s.plane.c = obj_hi - hi;
    } else {
      // Never visible: any plane in range will do.
      s.plane.c = obj_lo + (obj_hi - obj_lo) * depth;
    }
    s.texture = MakeTexture(o, scale, static_cast<std::uint64_t>(i), false);
    L.surfaces.push_back(std::move(s));
  }

  // Weak-texture field and its threshold: the weak_texture_fraction quantile
  // of the field over a grid of left-image positions.
  {
    Rng rng(o.seed, kStreamWeak, 0);
    L.weak.l0 = MakeLayer(0.35 * scale, rng.Uniform(0.0, kPi), 1.0f, rng);
    L.weak.l1 = MakeLayer(0.17 * scale, rng.Uniform(0.0, kPi), 0.5f, rng);
    L.weak.weak_contrast = static_cast<float>(o.weak_texture_contrast);
    if (o.weak_texture_fraction <= 0.0) {
      L.weak.threshold = -HUGE_VAL;
    } else if (o.weak_texture_fraction >= 1.0) {
      L.weak.threshold = HUGE_VAL;
    } else {
      constexpr int kGrid = 128;
      std::vector<double> v;
      v.reserve(kGrid * kGrid);
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i)
          v.push_back(L.weak.Value((i + 0.5) * W / kGrid - 0.5, (j + 0.5) * H / kGrid - 0.5));
      const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(o.weak_texture_fraction * static_cast<double>(v.size())));
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
      L.weak.threshold = v[k];
    }
  }
  return L;
}

}  // namespace synth_detail
}  // namespace segstereo
