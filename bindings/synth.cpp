// Bindings of synth.hpp: SynthOptions and the renderer.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "numpy_convert.hpp"
#include "segstereo/synth.hpp"

namespace py = pybind11;

namespace segstereo::py_bind {

namespace {

// Field table of SynthOptions: one line per field binds it and lists it in
// SynthOptions.FIELDS (the Python wrapper validates option names against it).
struct FieldBinder {
  OptionsClass<SynthOptions>& cls;
  py::list names;
  template <class T>
  FieldBinder& operator()(const char* name, T SynthOptions::*member, const char* doc) {
    cls.field(name, member, doc);
    names.append(name);
    return *this;
  }
};

py::dict SceneToDict(SynthScene&& scene) {
  py::dict d;
  d["left"] = ToNumpy(std::move(scene.left));
  d["right"] = ToNumpy(std::move(scene.right));
  d["gt"] = ToNumpy(std::move(scene.gt));
  d["gt_right"] = ToNumpy(std::move(scene.gt_right));
  d["nonocc"] = ToNumpy(std::move(scene.nonocc));
  d["nonocc_right"] = ToNumpy(std::move(scene.nonocc_right));
  d["labels"] = ToNumpy(std::move(scene.labels));
  d["labels_right"] = ToNumpy(std::move(scene.labels_right));
  d["ndisp"] = scene.ndisp;
  py::list surfaces;
  for (const SynthSurface& s : scene.surfaces) {
    py::dict e;
    e["shape"] = s.shape;
    e["a"] = s.a;
    e["b"] = s.b;
    e["c"] = s.c;
    e["texture"] = s.texture;
    surfaces.append(e);
  }
  d["surfaces"] = surfaces;
  return d;
}


}  // namespace

void BindSynth(py::module_& m) {
  OptionsClass<SynthOptions> cls(m, "SynthOptions",
                                 "Options of a synthetic scene; see segstereo/synth.hpp for units and ranges.");
  cls.def(py::init<>());
  FieldBinder bind{cls, py::list()};
  bind("width", &SynthOptions::width, "image width, pixels, >= 16")
      ("height", &SynthOptions::height, "image height, pixels, >= 16")
      ("seed", &SynthOptions::seed, "random seed, any non-negative 64-bit integer")
      ("num_objects", &SynthOptions::num_objects, "objects in front of the background, >= 0")
      ("min_disparity", &SynthOptions::min_disparity, "px, >= 0; negative: min_disparity_fraction * width")
      ("max_disparity", &SynthOptions::max_disparity, "px, (min, width]; negative: max_disparity_fraction * width")
      ("min_disparity_fraction", &SynthOptions::min_disparity_fraction, "of the width, [0, 1]")
      ("max_disparity_fraction", &SynthOptions::max_disparity_fraction, "of the width, [0, 1]")
      ("slanted_fraction", &SynthOptions::slanted_fraction, "probability an object is slanted, [0, 1]")
      ("max_slant", &SynthOptions::max_slant, "largest object disparity gradient, px/px, [0, 0.5]")
      ("noise_sigma", &SynthOptions::noise_sigma, "sensor noise std, grey levels, [0, 64]")
      ("aa_samples", &SynthOptions::aa_samples, "edge samples per pixel axis, [1, 16]")
      ("channels", &SynthOptions::channels, "1 (grey) or 3 (RGB)")
      ("texture_contrast", &SynthOptions::texture_contrast, "mean texture contrast, [0, 1]")
      ("texture_min_wavelength", &SynthOptions::texture_min_wavelength, "finest octave, px, [1, 1e6]")
      ("texture_max_wavelength_fraction", &SynthOptions::texture_max_wavelength_fraction,
       "coarsest octave, fraction of sqrt(W*H), (0, 4]")
      ("texture_persistence", &SynthOptions::texture_persistence, "octave amplitude ratio, (0, 1]")
      ("weak_texture_fraction", &SynthOptions::weak_texture_fraction, "weakly textured area fraction, [0, 1]")
      ("weak_texture_contrast", &SynthOptions::weak_texture_contrast, "contrast multiplier there, [0, 1]")
      ("colour_variation", &SynthOptions::colour_variation, "smooth colour variation, [0, 1]")
      ("right_gain", &SynthOptions::right_gain, "right view gain, (0, 4]")
      ("right_bias", &SynthOptions::right_bias, "right view bias, grey levels, [-255, 255]")
      ("ndisp_margin", &SynthOptions::ndisp_margin, "ndisp = ceil(max gt) + margin, [1, 1e6]")
      ("threads", &SynthOptions::threads, "worker threads, 0 = all cores; output does not depend on it");
  cls.attr("FIELDS") = py::tuple(bind.names);
  cls.attr("MIN_SIZE") = SynthOptions::kMinSize;
  cls.def("check", &SynthOptions::Check, "Raises ValueError naming the field when a value is out of range.");

  m.def(
      "_synth_render",
      [](const SynthOptions& options) {
        SynthScene scene;
        {
          py::gil_scoped_release release;
          scene = RenderSynthScene(options);
        }
        return SceneToDict(std::move(scene));
      },
      py::arg("options"), "Renders a synthetic scene; returns a dict of arrays (see segstereo.synth.scene).");
}

}  // namespace segstereo::py_bind
