// Synthetic piecewise-planar stereo scenes with exact ground truth.
//
// A scene is a slanted background plane plus `num_objects` planar objects
// (ellipses, rotated rectangles, star-shaped polygons) at different depths,
// occluding each other. A plane in 3-D projects to an affine disparity
// d = a*x + b*y + c in rectified image coordinates, so each surface is a
// region of the left image plus such a plane. Both views are rendered by exact
// geometry (no warping of an image): the left pixel (x, y) sees the surface
// with the largest d covering it; the right pixel (xr, y) sees the surface
// whose left-coordinate solution x of x - d(x, y) = xr lies inside its region,
// the largest d winning. Textures are functions of the left coordinates of the
// surface point, so both views show the same texture at corresponding points.
//
// Coordinates: pixel centres at integers, pixel (x, y) covers
// [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]. Conventions as everywhere in
// segstereo: float32 disparity, left reference, x_right = x_left - d.
//
// The scene is resolution independent: positions are fractions of the image
// size, sizes and texture wavelengths fractions of sqrt(width*height), the
// disparity range a fraction of the width; a larger image of the same seed
// shows the same scene with finer texture octaves added down to the band limit.
//
// Output is bit-identical for the same options on any machine and for any
// thread count (only IEEE basic operations in the per-pixel path, no libm
// transcendental functions, no floating-point contraction).
// See docs/SYNTH.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "segstereo/image.hpp"
#include "segstereo/threads.hpp"

namespace segstereo {

struct SynthOptions {
  // Image size in pixels. Each at least kMinSize (16): below it the scene
  // model has no room for objects, texture octaves or a disparity range. No
  // upper cap; the outputs take 24 bytes per pixel (RGB), 600 MB at 25 MP.
  int width = 640;
  int height = 480;
  // Seeds the layout, the textures and the sensor noise. Any value.
  std::uint64_t seed = 0;
  // Objects in front of the background, >= 0.
  int num_objects = 12;

  // Disparity range of the whole scene in pixels: every gt value (left and
  // right view) lies in [min_disparity, max_disparity]. Negative means
  // "derive from the *_fraction field and the width", which keeps the scene
  // identical at every resolution. Resolved: 0 <= min < max <= width.
  double min_disparity = -1.0;
  double max_disparity = -1.0;
  // Used when the pixel values above are negative: fraction of `width`,
  // 0 <= min_disparity_fraction < max_disparity_fraction <= 1.
  double min_disparity_fraction = 0.01;
  double max_disparity_fraction = 0.1;
  // Probability that an object is slanted (not fronto-parallel), [0, 1].
  double slanted_fraction = 0.5;
  // Largest disparity gradient |dd/dx|, |dd/dy| of a slanted object, pixels of
  // disparity per pixel, [0, 0.5]. Below 1 so that every surface maps to the
  // right view monotonically; the background's gradient is fixed by the range.
  double max_slant = 0.2;

  // Sensor noise: standard deviation of the independent per-pixel, per-channel,
  // per-view noise, grey levels (of 255), [0, 64]. 0 renders noise-free views.
  double noise_sigma = 1.5;
  // Samples per pixel axis for pixels that contain a surface edge (S*S box
  // samples), [1, 16]. 1 disables edge anti-aliasing.
  int aa_samples = 4;
  // Output channels: 1 (grey, luma of the RGB rendering) or 3 (RGB).
  int channels = 3;

  // Texture: a relative luminance modulation base*(1 + contrast*t(x, y)) with
  // t a multi-octave gradient noise (plus stripes or blobs on some surfaces).
  // Mean contrast of a surface's texture, [0, 1]; each surface draws its own
  // around this value.
  double texture_contrast = 0.6;
  // Finest octave wavelength in pixels (the band limit; point sampling below
  // about 2 px aliases), [1, 1e6].
  double texture_min_wavelength = 2.5;
  // Coarsest octave wavelength as a fraction of sqrt(width*height), (0, 4].
  // Octaves halve from here down to texture_min_wavelength.
  double texture_max_wavelength_fraction = 0.25;
  // Amplitude ratio between successive octaves (finer / coarser), (0, 1].
  // 0.5 is the 1/f spectrum of natural images; the default keeps more fine
  // detail, which is what matching needs at every scale.
  double texture_persistence = 0.8;
  // Fraction of the left image area that is weakly textured, [0, 1]: a
  // low-frequency field marks patches where the texture contrast is
  // multiplied by weak_texture_contrast.
  double weak_texture_fraction = 0.15;
  // Contrast multiplier inside weakly textured patches, [0, 1].
  double weak_texture_contrast = 0.05;
  // Strength of the smooth colour variation within a surface, [0, 1] (0 =
  // one base colour per surface).
  double colour_variation = 0.2;

  // Photometric difference of the right camera: right = gain*value + bias
  // before the noise, gain in (0, 4], bias in grey levels, [-255, 255].
  double right_gain = 1.0;
  double right_bias = 0.0;

  // ndisp = ceil(max gt over both views) + ndisp_margin, pixels, [1, 1e6]:
  // every gt value is < ndisp.
  int ndisp_margin = 1;
  // Worker threads; 0 = std::thread::hardware_concurrency(), at most one per
  // 4 rows. The output does not depend on it. [0, kMaxThreads] (1024,
  // threads.hpp).
  int threads = 0;

  static constexpr int kMinSize = 16;

  // Throws InvalidArgument naming the field when a value is out of range.
  void Check() const;
  // The resolved disparity range in pixels (after Check()).
  double ResolvedMinDisparity() const;
  double ResolvedMaxDisparity() const;
};

// One surface of the scene: label index = position in SynthScene::surfaces.
struct SynthSurface {
  std::string shape;  // "background", "ellipse", "rectangle" or "polygon"
  // Disparity plane in left-image pixel coordinates: d = a*x + b*y + c.
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
  std::string texture;  // "noise", "stripes" or "blobs"
};

struct SynthScene {
  Image<std::uint8_t> left;   // width x height x channels
  Image<std::uint8_t> right;  // width x height x channels
  // Left-view disparity at pixel centres (exact, of the surface the centre
  // sees; finite everywhere). float32.
  Image<float> gt;
  // Right-view disparity at pixel centres: x_left = x_right + d.
  Image<float> gt_right;
  // Left view: 255 where the point is visible in the right view, 128 where it
  // is occluded or falls outside the right frame (Middlebury mask0nocc).
  Image<std::uint8_t> nonocc;
  // Right view: 255 where visible in the left view, 128 otherwise.
  Image<std::uint8_t> nonocc_right;
  // Surface index seen at each pixel centre (0 = background), both views.
  Image<std::int32_t> labels;
  Image<std::int32_t> labels_right;
  // Disparity search bound: ceil(max gt over both views) + ndisp_margin.
  int ndisp = 0;
  std::vector<SynthSurface> surfaces;
};

// Renders the scene described by `options` (Check()ed first).
SynthScene RenderSynthScene(const SynthOptions& options);

}  // namespace segstereo
