// Bindings of synth.hpp: SynthOptions, the renderer, and private minimal PNG /
// PFM writers for the `segstereo synth` command until the public I/O module
// (io.hpp) is bound; they are underscore names so nothing depends on them.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "numpy_convert.hpp"
#include "segstereo/synth.hpp"

namespace py = pybind11;

namespace segstereo::py_bind {

namespace {

// Field table of SynthOptions: one line per field binds it and lists it in
// SynthOptions.FIELDS (the Python wrapper validates option names against it).
struct FieldBinder {
  py::class_<SynthOptions>& cls;
  py::list names;
  template <class T>
  FieldBinder& operator()(const char* name, T SynthOptions::*member, const char* doc) {
    cls.def_readwrite(name, member, doc);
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

// PNG through OpenCV (RGB in, BGR for OpenCV). uint8 or uint16, 1 or 3 channels.
void WritePngPrivate(const std::string& path, const py::handle& array) {
  ArrayImage img = ToInputImage(array, "image");
  const ImageView& v = img.view;
  if (v.channels != 1 && v.channels != 3)
    throw TypeMismatch("image: " + std::to_string(v.channels) + " channels; allowed: 1 or 3");
  const int depth = v.type == PixelType::kU8 ? CV_8U : CV_16U;
  cv::Mat mat(v.height, v.width, CV_MAKETYPE(depth, v.channels));
  const std::size_t row_bytes = static_cast<std::size_t>(v.width) * v.channels * BytesPerSample(v.type);
  for (int y = 0; y < v.height; ++y) std::memcpy(mat.ptr(y), v.data + static_cast<std::ptrdiff_t>(y) * v.stride, row_bytes);
  if (v.channels == 3) cv::cvtColor(mat, mat, cv::COLOR_RGB2BGR);
  bool ok = false;
  {
    py::gil_scoped_release release;
    try {
      ok = cv::imwrite(path, mat);
    } catch (const cv::Exception& e) {
      throw IoError(path + ": cannot write PNG: " + e.what());
    }
  }
  if (!ok) throw IoError(path + ": cannot write PNG (OpenCV imwrite failed)");
}

// Middlebury PFM: "Pf", width height, scale -1.0 (little-endian), rows bottom to top.
void WritePfmPrivate(const std::string& path, const py::handle& array) {
  ArrayImage img = ToImageView(array, "disparity", true);
  const ImageView& v = img.view;
  if (v.type != PixelType::kF32 || v.channels != 1)
    throw TypeMismatch("disparity: expected a 2-D float32 array, got " + v.Describe());
  std::vector<char> bytes;
  const std::string header = "Pf\n" + std::to_string(v.width) + " " + std::to_string(v.height) + "\n-1.0\n";
  bytes.insert(bytes.end(), header.begin(), header.end());
  bytes.reserve(header.size() + v.pixel_count() * 4);
  for (int y = v.height - 1; y >= 0; --y) {
    const float* row = v.row<float>(y);
    for (int x = 0; x < v.width; ++x) {
      std::uint32_t u;
      std::memcpy(&u, &row[x], 4);
      // Little-endian whatever the host's byte order.
      for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<char>((u >> (8 * k)) & 0xFFu));
    }
  }
  py::gil_scoped_release release;
  std::ofstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open for writing");
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw IoError(path + ": write failed");
}

}  // namespace

void BindSynth(py::module_& m) {
  py::class_<SynthOptions> cls(m, "SynthOptions",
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
  m.def("_synth_write_png", &WritePngPrivate, py::arg("path"), py::arg("array"),
        "Private PNG writer (until segstereo.write_image lands).");
  m.def("_synth_write_pfm", &WritePfmPrivate, py::arg("path"), py::arg("array"),
        "Private Middlebury PFM writer (until segstereo.write_pfm lands).");
}

}  // namespace segstereo::py_bind
