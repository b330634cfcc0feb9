// Python bindings of resize.hpp.
#include <pybind11/pybind11.h>

#include <string>
#include <utility>

#include "numpy_convert.hpp"
#include "segstereo/resize.hpp"

namespace segstereo::py_bind {

void BindResize(py::module_& m) {
  m.def(
      "resize",
      [](const py::handle& image, int width, int height, const std::string& interpolation) -> py::object {
        const Interpolation how = ParseInterpolation(interpolation);
        // The shared converter also admits int32, which cv::resize cannot
        // interpolate: name the dtypes resize itself allows.
        if (py::isinstance<py::array>(image)) {
          const std::string dtype = py::str(py::reinterpret_borrow<py::array>(image).dtype().attr("name"));
          if (dtype != "uint8" && dtype != "uint16" && dtype != "float32")
            throw TypeMismatch("resize: image: dtype " + dtype + " is not supported; allowed: uint8, uint16, float32");
        }
        ArrayImage in = ToImageView(image, "resize: image", /*allow_float=*/true);
        ResizedImage out;
        {
          py::gil_scoped_release release;
          out = Resize(in.view, width, height, how);
        }
        if (out.type == PixelType::kU16) return ToNumpy(std::move(out.u16));
        if (out.type == PixelType::kF32) return ToNumpy(std::move(out.f32));
        return ToNumpy(std::move(out.u8));
      },
      py::arg("image"), py::arg("width"), py::arg("height"), py::arg("interpolation") = "linear",
      "Resample an image (uint8, uint16 or float32; (H, W) or (H, W, C) with C in 1, 3, 4) to width x height "
      "with cv::resize. interpolation: 'nearest' (centre-aligned; for labels, masks and ground truth), "
      "'linear', 'cubic' or 'area' (for downscaling pictures). Pixel centres are aligned, so a disparity map "
      "of the resized pair is the old one times width_out / width_in. float32: any output sample whose "
      "interpolation support holds a non-finite input is +inf. Returns a new array of the input's dtype; "
      "(H, W) for one channel.");
}

}  // namespace segstereo::py_bind
