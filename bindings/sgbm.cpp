// Python bindings of sgbm.hpp.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "numpy_convert.hpp"
#include "segstereo/sgbm.hpp"

namespace segstereo::py_bind {

void BindSgbm(py::module_& m) {
  py::enum_<SgbmMode>(m, "SgbmMode", "cv::StereoSGBM path modes")
      .value("SGBM", SgbmMode::kSgbm)
      .value("HH", SgbmMode::kHH)
      .value("SGBM_3WAY", SgbmMode::kSgbm3Way)
      .value("HH4", SgbmMode::kHH4);
  OptionsClass<SgbmOptions>(m, "SgbmOptions", "Options of run_sgbm; fields as in sgbm.hpp")
      .def(py::init<>())
      .field("ndisp", &SgbmOptions::ndisp)
      .field("min_disparity", &SgbmOptions::min_disparity)
      .field("block_size", &SgbmOptions::block_size)
      .field("p1", &SgbmOptions::p1)
      .field("p2", &SgbmOptions::p2)
      .field("uniqueness_ratio", &SgbmOptions::uniqueness_ratio)
      .field("disp12_max_diff", &SgbmOptions::disp12_max_diff)
      .field("speckle_window_size", &SgbmOptions::speckle_window_size)
      .field("speckle_range", &SgbmOptions::speckle_range)
      .field("pre_filter_cap", &SgbmOptions::pre_filter_cap)
      .field("mode", &SgbmOptions::mode)
      .field("pad_left", &SgbmOptions::pad_left)
      .def("check", &SgbmOptions::Check, "raises ValueError naming the first bad field")
      .def("num_disparities", &SgbmOptions::NumDisparities, "ndisp rounded up to a multiple of 16");
  m.def(
      "run_sgbm",
      [](const py::handle& left, const py::handle& right, const SgbmOptions& options) {
        auto [l, r] = ToInputPair(left, right, "sgbm: left", "sgbm: right");
        DisparityImage d;
        {
          py::gil_scoped_release release;
          d = RunSgbm(l.view, r.view, options);
        }
        return ToNumpy(std::move(d));
      },
      py::arg("left"), py::arg("right"), py::arg("options"),
      "OpenCV StereoSGBM on one thread: float32 disparity, +inf invalid.");
  m.def(
      "run_opencv_sgbm",
      [](const py::handle& left, const py::handle& right, const SgbmOptions& options) {
        auto [l, r] = ToInputPair(left, right, "sgbm_opencv: left", "sgbm_opencv: right");
        py::array_t<std::int16_t> out({static_cast<py::ssize_t>(l.view.height), static_cast<py::ssize_t>(l.view.width)});
        std::int16_t* const data = out.mutable_data();
        const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(out.strides(0));
        {
          py::gil_scoped_release release;
          RunOpenCvSgbm(l.view, r.view, options, data, stride);
        }
        return out;
      },
      py::arg("left"), py::arg("right"), py::arg("options"),
      "OpenCV StereoSGBM as called directly (no copies, no padding): its int16 output (disparity * 16).");
}

}  // namespace segstereo::py_bind
