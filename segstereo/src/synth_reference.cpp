// Synthetic scenes: the slow, obviously-correct oracle of the renderer.
//
// The scene model evaluated literally, one point at a time: the left view at
// (x, y) sees the surface with the largest d among those whose region
// contains (x, y); the right view at (xr, y) sees, among the surfaces whose
// solution x of x - d(x, y) = xr lies in their region, the one with the
// largest d. A pixel is shaded at its centre when all its S*S samples see the
// centre's surface, else it averages the samples. No scanlines, no envelope.
#include <cmath>

#include "synth_internal.hpp"

namespace segstereo::synth_detail {

namespace {

// Surface seen at (x, y) of a view (0 left, 1 right); ties go to the later surface.
int Winner(const Layout& L, int view, double x, double y) {
  int best = -1;
  double best_d = -HUGE_VAL;
  for (std::size_t s = 0; s < L.surfaces.size(); ++s) {
    const Surface& surf = L.surfaces[s];
    const double xl = view == 0 ? x : surf.plane.LeftX(x, y);
    if (!surf.shape.Contains(xl, y)) continue;
    const double d = surf.plane.At(xl, y);
    if (d >= best_d) {
      best = static_cast<int>(s);
      best_d = d;
    }
  }
  return best;
}

}  // namespace

SynthScene RenderSynthSceneReference(const SynthOptions& options) {
  options.Check();
  const Layout L = MakeLayout(options);
  const int W = options.width, H = options.height, S = options.aa_samples, nc = options.channels;
  SynthScene scene;
  scene.left.Reset(W, H, nc);
  scene.right.Reset(W, H, nc);
  scene.gt.Reset(W, H);
  scene.gt_right.Reset(W, H);
  scene.nonocc.Reset(W, H);
  scene.nonocc_right.Reset(W, H);
  scene.labels.Reset(W, H);
  scene.labels_right.Reset(W, H);
  for (int view = 0; view < 2; ++view) {
    Image<float>& gt = view == 0 ? scene.gt : scene.gt_right;
    Image<std::int32_t>& labels = view == 0 ? scene.labels : scene.labels_right;
    Image<std::uint8_t>& nonocc = view == 0 ? scene.nonocc : scene.nonocc_right;
    Image<std::uint8_t>& img = view == 0 ? scene.left : scene.right;
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        const double xc = x, yc = y;
        const int sc = Winner(L, view, xc, yc);
        const Surface& s = L.surfaces[static_cast<std::size_t>(sc)];
        const double xl = view == 0 ? xc : s.plane.LeftX(xc, yc);
        const double d = s.plane.At(xl, yc);
        gt.at(x, y) = static_cast<float>(d);
        labels.at(x, y) = sc;
        const double xo = view == 0 ? xc - d : xc + d;
        nonocc.at(x, y) = (xo >= -0.5 && xo < W - 0.5 && Winner(L, 1 - view, xo, yc) == sc) ? 255 : 128;
        bool pure = true;
        for (int j = 0; j < S; ++j)
          for (int i = 0; i < S; ++i)
            if (Winner(L, view, xc + SampleOffset(i, S), yc + SampleOffset(j, S)) != sc) pure = false;
        float rgb[3];
        if (pure) {
          Shade(L, s, xl, yc, rgb);
        } else {
          double acc[3] = {0.0, 0.0, 0.0};
          for (int j = 0; j < S; ++j) {
            for (int i = 0; i < S; ++i) {
              const double xs = xc + SampleOffset(i, S), ys = yc + SampleOffset(j, S);
              const Surface& w = L.surfaces[static_cast<std::size_t>(Winner(L, view, xs, ys))];
              float sample[3];
              Shade(L, w, view == 0 ? xs : w.plane.LeftX(xs, ys), ys, sample);
              for (int c = 0; c < 3; ++c) acc[c] += sample[c];
            }
          }
          for (int c = 0; c < 3; ++c) rgb[c] = static_cast<float>(acc[c] * (1.0 / (static_cast<double>(S) * S)));
        }
        WritePixel(L, view, x, y, rgb, &img.at(x, y));
      }
    }
  }
  FinishScene(L, options.ndisp_margin, scene);
  return scene;
}

}  // namespace segstereo::synth_detail
