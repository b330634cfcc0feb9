#include "numpy_convert.hpp"

#include <limits>

namespace segstereo::py_bind {

namespace {

PixelType DtypeToPixelType(const py::dtype& dt, const char* what, bool allow_float) {
  if (dt.is(py::dtype::of<std::uint8_t>())) return PixelType::kU8;
  if (dt.is(py::dtype::of<std::uint16_t>())) return PixelType::kU16;
  if (allow_float && dt.is(py::dtype::of<float>())) return PixelType::kF32;
  if (allow_float && dt.is(py::dtype::of<std::int32_t>())) return PixelType::kI32;
  throw TypeMismatch(std::string(what) + ": dtype " + std::string(py::str(static_cast<const py::handle&>(dt))) + " is not supported; allowed: " +
                     (allow_float ? "uint8, uint16, int32 or float32" : "uint8 or uint16"));
}

}  // namespace

static std::string ShapeString(const py::array& arr) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < arr.ndim(); ++i) s += (i ? ", " : "") + std::to_string(arr.shape(i));
  return s + (arr.ndim() == 1 ? ",)" : ")");
}

ArrayImage ToImageView(const py::handle& obj, const char* what, bool allow_float) {
  if (!py::isinstance<py::array>(obj))
    throw TypeMismatch(std::string(what) + ": expected a numpy array, got " +
                       std::string(py::str(obj.get_type().attr("__name__"))));
  py::array arr = py::reinterpret_borrow<py::array>(obj);
  if (arr.ndim() != 2 && arr.ndim() != 3)
    throw TypeMismatch(std::string(what) + ": expected a 2-D (H, W) or 3-D (H, W, C) array, got shape " +
                       ShapeString(arr));
  const PixelType type = DtypeToPixelType(arr.dtype(), what, allow_float);
  const py::ssize_t h = arr.shape(0), w = arr.shape(1), c = arr.ndim() == 3 ? arr.shape(2) : 1;
  if (h <= 0 || w <= 0 || c <= 0)
    throw InvalidArgument(std::string(what) + ": array is empty (shape " + ShapeString(arr) +
                          "); width and height must be at least 1");
  if (w > std::numeric_limits<int>::max() || h > std::numeric_limits<int>::max() ||
      c > std::numeric_limits<int>::max())
    throw InvalidArgument(std::string(what) + ": array shape " + ShapeString(arr) + " is too large");
  const py::ssize_t item = arr.itemsize();
  // Pixels within a row must be contiguous; rows may have any stride (negative
  // too). Otherwise (a horizontally flipped or channel-sliced view) copy once.
  const bool inner_ok =
      arr.ndim() == 2 ? arr.strides(1) == item : (arr.strides(2) == item && arr.strides(1) == item * c);
  if (!inner_ok)
    arr = py::reinterpret_steal<py::array>(py::module_::import("numpy").attr("ascontiguousarray")(arr).release());
  ArrayImage out;
  out.view = ImageView(arr.data(), static_cast<int>(w), static_cast<int>(h), static_cast<int>(c), type,
                       static_cast<std::ptrdiff_t>(arr.strides(0)));
  out.array = std::move(arr);
  return out;
}

ArrayImage ToInputImage(const py::handle& obj, const char* what) {
  ArrayImage img = ToImageView(obj, what, false);
  CheckInputImage(img.view, what);
  return img;
}

void RegisterExceptions(py::module_& m) {
  (void)m;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const TypeMismatch& e) {
      PyErr_SetString(PyExc_TypeError, e.what());
    } catch (const FileNotFound& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const FormatError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace segstereo::py_bind
