// Python bindings of io.hpp and calib.hpp: PFM, KITTI PNG, images, calibration.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "numpy_convert.hpp"
#include "segstereo/calib.hpp"
#include "segstereo/io.hpp"

namespace segstereo::py_bind {

namespace fs = std::filesystem;

namespace {

py::array LoadedToNumpy(LoadedImage&& img) {
  if (img.type == PixelType::kU16) return ToNumpy(std::move(img.u16));
  return ToNumpy(std::move(img.u8));
}

const char* const kCalibRequired[] = {"cam0", "cam1", "doffs", "baseline", "width", "height", "ndisp"};
const char* const kCalibOptional[] = {"isint", "vmin", "vmax", "dyavg", "dymax"};

py::dict CalibToDict(const MiddleburyCalib& c) {
  py::dict d;
  d["cam0"] = py::cast(c.cam0);
  d["cam1"] = py::cast(c.cam1);
  d["doffs"] = c.doffs;
  d["baseline"] = c.baseline;
  d["width"] = c.width;
  d["height"] = c.height;
  d["ndisp"] = c.ndisp;
  if (c.isint) d["isint"] = *c.isint;
  if (c.vmin) d["vmin"] = *c.vmin;
  if (c.vmax) d["vmax"] = *c.vmax;
  if (c.dyavg) d["dyavg"] = *c.dyavg;
  if (c.dymax) d["dymax"] = *c.dymax;
  for (const auto& [k, v] : c.extra) d[py::str(k)] = v;
  return d;
}

std::string Where(const std::string& key) { return "write_calib: key '" + key + "': "; }

double DictNumber(const py::handle& v, const std::string& key) {
  try {
    const double x = py::float_(py::reinterpret_borrow<py::object>(v));
    if (!std::isfinite(x)) throw InvalidArgument(Where(key) + "must be finite, got " + std::string(py::repr(v)));
    return x;
  } catch (const py::error_already_set&) {
    throw InvalidArgument(Where(key) + "expected a number, got " + std::string(py::repr(v)));
  }
}

int DictInt(const py::handle& v, const std::string& key) {
  const double x = DictNumber(v, key);
  if (x != std::floor(x) || std::abs(x) > 2147483647.0)
    throw InvalidArgument(Where(key) + "expected a whole number, got " + std::string(py::repr(v)));
  return static_cast<int>(x);
}

Eigen::Matrix3d DictMatrix(const py::handle& v, const std::string& key) {
  py::object np = py::module_::import("numpy");
  py::array arr;
  try {
    arr = np.attr("asarray")(v, np.attr("float64"));
  } catch (const py::error_already_set&) {
    throw InvalidArgument(Where(key) + "expected a 3x3 matrix of numbers, got " + std::string(py::repr(v)));
  }
  if (arr.ndim() != 2 || arr.shape(0) != 3 || arr.shape(1) != 3)
    throw InvalidArgument(Where(key) + "expected a 3x3 matrix, got shape " +
                          std::string(py::str(arr.attr("shape"))));
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = py::float_(arr[py::make_tuple(r, c)]);
  return m;
}

MiddleburyCalib DictToCalib(const py::dict& d) {
  for (const char* key : kCalibRequired)
    if (!d.contains(key))
      throw InvalidArgument(std::string("write_calib: required key '") + key +
                            "' is missing (needed: cam0, cam1, doffs, baseline, width, height, ndisp)");
  MiddleburyCalib c;
  c.cam0 = DictMatrix(d["cam0"], "cam0");
  c.cam1 = DictMatrix(d["cam1"], "cam1");
  c.doffs = DictNumber(d["doffs"], "doffs");
  c.baseline = DictNumber(d["baseline"], "baseline");
  c.width = DictInt(d["width"], "width");
  c.height = DictInt(d["height"], "height");
  c.ndisp = DictInt(d["ndisp"], "ndisp");
  auto present = [&](const char* k) { return d.contains(k) && !d[k].is_none(); };
  if (present("isint")) c.isint = DictInt(d["isint"], "isint");
  if (present("vmin")) c.vmin = DictNumber(d["vmin"], "vmin");
  if (present("vmax")) c.vmax = DictNumber(d["vmax"], "vmax");
  if (present("dyavg")) c.dyavg = DictNumber(d["dyavg"], "dyavg");
  if (present("dymax")) c.dymax = DictNumber(d["dymax"], "dymax");
  std::set<std::string> known(std::begin(kCalibRequired), std::end(kCalibRequired));
  known.insert(std::begin(kCalibOptional), std::end(kCalibOptional));
  for (const auto& item : d) {
    if (!py::isinstance<py::str>(item.first))
      throw InvalidArgument("write_calib: keys must be strings, got " + std::string(py::repr(item.first)));
    const std::string key = py::str(item.first);
    if (!known.count(key) && !item.second.is_none()) c.extra.emplace_back(key, std::string(py::str(item.second)));
  }
  return c;
}

py::dict KittiToDict(const KittiCalib& c) {
  py::dict d;
  for (int i = 0; i < 4; ++i)
    if (c.P[i]) d[py::str("P" + std::to_string(i))] = py::cast(*c.P[i]);
  d["focal"] = c.Focal(0);
  d["cx"] = (*c.P[0])(0, 2);
  d["cy"] = (*c.P[0])(1, 2);
  d["baseline"] = c.Baseline(0, 1);
  if (c.P[2] && c.P[3]) d["baseline_23"] = c.Baseline(2, 3);
  return d;
}

}  // namespace

void BindIo(py::module_& m) {
  m.def(
      "read_pfm",
      [](const fs::path& path) {
        Image<float> img;
        {
          py::gil_scoped_release release;
          img = ReadPfm(path.string());
        }
        return ToNumpy(std::move(img));
      },
      py::arg("path"),
      "Reads a PFM file ('Pf' -> float32 (H, W), 'PF' -> float32 (H, W, 3)), row 0 at the top, +inf kept.");
  m.def(
      "write_pfm",
      [](const fs::path& path, const py::handle& array) {
        ArrayImage a = ToFloatImage(array, "write_pfm: array", {1, 3});
        py::gil_scoped_release release;
        WritePfm(path.string(), a.view);
      },
      py::arg("path"), py::arg("array"),
      "Writes a float32 (H, W) or (H, W, 3) array as PFM (little-endian, scale -1, rows bottom to top).");
  m.def(
      "read_kitti_disparity",
      [](const fs::path& path) {
        DisparityImage img;
        {
          py::gil_scoped_release release;
          img = ReadKittiDisparity(path.string());
        }
        return ToNumpy(std::move(img));
      },
      py::arg("path"), "Reads a KITTI 16-bit disparity PNG: float32 value/256, 0 -> +inf.");
  m.def(
      "write_kitti_disparity",
      [](const fs::path& path, const py::handle& array) {
        ArrayImage a = ToDisparity(array, "write_kitti_disparity: disparity");
        py::gil_scoped_release release;
        WriteKittiDisparity(path.string(), a.view);
      },
      py::arg("path"), py::arg("disparity"),
      "Writes float32 (H, W) disparity as a KITTI PNG: round(d*256), +inf -> 0, a finite d that would round "
      "to 0 -> 1. ValueError for negative, NaN or too large (>= 255.998) values.");
  m.def(
      "read_image",
      [](const fs::path& path, const std::string& mode) {
        const ReadMode rm = ParseReadMode(mode);
        LoadedImage img;
        {
          py::gil_scoped_release release;
          img = ReadImage(path.string(), rm);
        }
        return LoadedToNumpy(std::move(img));
      },
      py::arg("path"), py::arg("mode") = "unchanged",
      "Reads an image: uint8 or uint16 as stored, (H, W) grey or (H, W, 3) RGB, alpha dropped. "
      "mode: 'unchanged' | 'grey' | 'colour'. Palette images give their palette colours.");
  m.def(
      "write_image",
      [](const fs::path& path, const py::handle& array) {
        ArrayImage a = ToImageView(array, "write_image: array", false);
        py::gil_scoped_release release;
        WriteImage(path.string(), a.view);
      },
      py::arg("path"), py::arg("array"),
      "Writes uint8/uint16 (H, W) or (H, W, 3|4) RGB(A) as .png, .ppm (RGB) or .pgm (grey).");
  m.def(
      "read_calib",
      [](const fs::path& path) {
        MiddleburyCalib c;
        {
          py::gil_scoped_release release;
          c = ReadMiddleburyCalib(path.string());
        }
        return CalibToDict(c);
      },
      py::arg("path"), "Reads a Middlebury calib.txt into a dict (cam0/cam1 as 3x3 float64 arrays).");
  m.def(
      "write_calib",
      [](const fs::path& path, const py::dict& calib) {
        const MiddleburyCalib c = DictToCalib(calib);
        py::gil_scoped_release release;
        WriteMiddleburyCalib(path.string(), c);
      },
      py::arg("path"), py::arg("calib"), "Writes a dict like read_calib's as a Middlebury calib.txt.");
  m.def(
      "read_kitti_calib",
      [](const fs::path& path) {
        KittiCalib c;
        {
          py::gil_scoped_release release;
          c = ReadKittiCalib(path.string());
        }
        return KittiToDict(c);
      },
      py::arg("path"),
      "Reads a KITTI calib.txt: P0..P3 (3x4), focal [px], cx, cy, baseline [m] between cameras 0 and 1, "
      "and baseline_23 when P2 and P3 are present.");
  m.def(
      "disparity_to_depth",
      [](const py::handle& disparity, double baseline, double focal, double doffs) {
        ArrayImage a = ToDisparity(disparity, "disparity_to_depth: disparity");
        Image<float> depth;
        {
          py::gil_scoped_release release;
          depth = DisparityToDepth(a.view, baseline, focal, doffs);
        }
        return ToNumpy(std::move(depth));
      },
      py::arg("disparity"), py::arg("baseline"), py::arg("focal"), py::arg("doffs") = 0.0,
      "Z = baseline * focal / (d + doffs) (float32, baseline's unit); +inf where d is invalid or d + doffs <= 0.");
}

}  // namespace segstereo::py_bind
