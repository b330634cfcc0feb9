#include "numpy_convert.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace segstereo::py_bind {

namespace {

std::string ShapeString(const py::array& arr) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < arr.ndim(); ++i) s += (i ? ", " : "") + std::to_string(arr.shape(i));
  return s + (arr.ndim() == 1 ? ",)" : ")");
}

std::string DtypeName(const py::dtype& dt) { return py::str(dt.attr("name")); }

// Read through Python attributes, not pybind11's C struct proxies: pybind11
// before 2.12 assumes numpy 1's PyArray_Descr layout and reads a wrong
// itemsize (and fields) under numpy 2.
char DtypeKind(const py::dtype& dt) { return py::str(dt.attr("kind")).cast<std::string>()[0]; }
py::ssize_t DtypeSize(const py::dtype& dt) { return dt.attr("itemsize").cast<py::ssize_t>(); }

// Compared by kind and size instead of dtype identity so that equivalent
// dtypes (any byte order, aliases) are recognised.
bool DtypeMatches(const py::dtype& dt, PixelType t) {
  const char kind = DtypeKind(dt);
  const py::ssize_t size = DtypeSize(dt);
  switch (t) {
    case PixelType::kU8: return kind == 'u' && size == 1;
    case PixelType::kU16: return kind == 'u' && size == 2;
    case PixelType::kI32: return kind == 'i' && size == 4;
    case PixelType::kF32: return kind == 'f' && size == 4;
  }
  return false;
}

py::dtype NativeDtype(PixelType t) {
  switch (t) {
    case PixelType::kU8: return py::dtype::of<std::uint8_t>();
    case PixelType::kU16: return py::dtype::of<std::uint16_t>();
    case PixelType::kI32: return py::dtype::of<std::int32_t>();
    case PixelType::kF32: return py::dtype::of<float>();
  }
  return py::dtype::of<std::uint8_t>();
}

std::string AllowedNames(const std::vector<PixelType>& allowed) {
  std::string s;
  for (std::size_t i = 0; i < allowed.size(); ++i)
    s += (i == 0 ? "" : (i + 1 == allowed.size() ? " or " : ", ")) + std::string(PixelTypeName(allowed[i]));
  return s;
}

// The general conversion: dtype among `allowed`, 2-D, or 3-D when allow_3d.
ArrayImage ToView(const py::handle& obj, const char* what, const std::vector<PixelType>& allowed, bool allow_3d) {
  if (!py::isinstance<py::array>(obj))
    throw TypeMismatch(std::string(what) + ": expected a numpy array, got " +
                       std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  py::array arr = py::reinterpret_borrow<py::array>(obj);
  if (arr.ndim() != 2 && !(allow_3d && arr.ndim() == 3))
    throw TypeMismatch(std::string(what) + ": expected a " +
                       (allow_3d ? "2-D (H, W) or 3-D (H, W, C)" : "2-D (H, W)") + " array, got shape " +
                       ShapeString(arr));
  const py::dtype dt = arr.dtype();
  PixelType type = PixelType::kU8;
  bool found = false;
  for (PixelType t : allowed)
    if (DtypeMatches(dt, t)) type = t, found = true;
  if (!found)
    throw TypeMismatch(std::string(what) + ": dtype " + DtypeName(dt) + " is not supported; allowed: " +
                       AllowedNames(allowed));
  const py::ssize_t h = arr.shape(0), w = arr.shape(1), c = arr.ndim() == 3 ? arr.shape(2) : 1;
  if (h <= 0 || w <= 0 || c <= 0)
    throw InvalidArgument(std::string(what) + ": array is empty (shape " + ShapeString(arr) +
                          "); width and height must be at least 1");
  if (w > std::numeric_limits<int>::max() || h > std::numeric_limits<int>::max() ||
      c > std::numeric_limits<int>::max())
    throw InvalidArgument(std::string(what) + ": array shape " + ShapeString(arr) + " is too large");
  const py::ssize_t item = static_cast<py::ssize_t>(BytesPerSample(type));
  // Pixels within a row must be contiguous; rows may have any stride (negative
  // too) as long as they do not overlap. Otherwise copy once, as also for
  // unaligned data (typed access needs alignment) or a foreign byte order.
  const bool inner_ok =
      arr.ndim() == 2 ? arr.strides(1) == item : (arr.strides(2) == item && arr.strides(1) == item * c);
  const py::ssize_t row_bytes = item * c * w;
  const py::ssize_t abs_row_stride = arr.strides(0) < 0 ? -arr.strides(0) : arr.strides(0);
  const bool rows_ok = h == 1 || abs_row_stride >= row_bytes;
  bool aligned = reinterpret_cast<std::uintptr_t>(arr.data()) % static_cast<std::uintptr_t>(item) == 0;
  for (py::ssize_t i = 0; i < arr.ndim(); ++i) aligned = aligned && arr.strides(i) % item == 0;
  const bool native = py::bool_(dt.attr("isnative"));
  if (!inner_ok || !rows_ok || !aligned || !native)
    arr = py::reinterpret_steal<py::array>(
        py::module_::import("numpy").attr("ascontiguousarray")(arr, NativeDtype(type)).release());
  ArrayImage out;
  // A single row may carry any stride (numpy reports 0 or anything for it); use the row size.
  const std::ptrdiff_t stride = h == 1 ? static_cast<std::ptrdiff_t>(row_bytes) : static_cast<std::ptrdiff_t>(arr.strides(0));
  out.view = ImageView(arr.data(), static_cast<int>(w), static_cast<int>(h), static_cast<int>(c), type, stride);
  out.array = std::move(arr);
  return out;
}

}  // namespace

ArrayImage ToImageView(const py::handle& obj, const char* what, bool allow_float) {
  if (allow_float)
    return ToView(obj, what, {PixelType::kU8, PixelType::kU16, PixelType::kI32, PixelType::kF32}, true);
  return ToView(obj, what, {PixelType::kU8, PixelType::kU16}, true);
}

ArrayImage ToInputImage(const py::handle& obj, const char* what) {
  // Float arrays (float16/32/64) in [0, 1]: their uint16 copy (FloatToU16),
  // which every function taking input images accepts. float64 goes through
  // float32 first (a value that float32 cannot hold becomes inf: refused).
  if (py::isinstance<py::array>(obj) && py::reinterpret_borrow<py::array>(obj).dtype().kind() == 'f') {
    py::array f32 = py::reinterpret_steal<py::array>(
        py::module_::import("numpy").attr("asarray")(obj, py::dtype::of<float>()).release());
    const ArrayImage f = ToView(f32, what, {PixelType::kF32}, true);
    Image<std::uint16_t> converted;
    {
      py::gil_scoped_release release;  // f holds the samples; no Python object is touched
      converted = FloatToU16(f.view, what);
    }
    py::array u16 = ToNumpy(std::move(converted));
    return ToView(u16, what, {PixelType::kU16}, true);
  }
  ArrayImage img = ToImageView(obj, what, false);
  CheckInputImage(img.view, what);
  return img;
}

std::pair<ArrayImage, ArrayImage> ToInputPair(const py::handle& left, const py::handle& right, const char* what_left,
                                              const char* what_right) {
  if (py::isinstance<py::array>(left) && py::isinstance<py::array>(right)) {
    const py::dtype dl = py::reinterpret_borrow<py::array>(left).dtype();
    const py::dtype dr = py::reinterpret_borrow<py::array>(right).dtype();
    if ((dl.kind() == 'f') != (dr.kind() == 'f'))
      throw InvalidArgument(std::string(what_left) + " and " + what_right +
                            " must both be float or both be integer images, got " + DtypeName(dl) + " and " +
                            DtypeName(dr));
  }
  ArrayImage l = ToInputImage(left, what_left);
  ArrayImage r = ToInputImage(right, what_right);
  return {std::move(l), std::move(r)};
}

ArrayImage ToFloatImage(const py::handle& obj, const char* what, const std::vector<int>& channels) {
  ArrayImage img = ToView(obj, what, {PixelType::kF32}, true);
  if (std::find(channels.begin(), channels.end(), img.view.channels) == channels.end()) {
    std::string allowed;
    for (std::size_t i = 0; i < channels.size(); ++i) allowed += (i ? " or " : "") + std::to_string(channels[i]);
    throw TypeMismatch(std::string(what) + ": " + std::to_string(img.view.channels) +
                       " channels is not supported; allowed: " + allowed);
  }
  return img;
}

ArrayImage ToDisparity(const py::handle& obj, const char* what) {
  // (H, W, 1) is accepted as (H, W): same memory layout.
  return ToFloatImage(obj, what, {1});
}

ArrayImage ToMask(const py::handle& obj, const char* what) {
  if (py::isinstance<py::array>(obj)) {
    py::array arr = py::reinterpret_borrow<py::array>(obj);
    if (DtypeKind(arr.dtype()) == 'b') {
      // bool -> 0/255, the Middlebury mask convention.
      py::object np = py::module_::import("numpy");
      py::object u8 = np.attr("where")(arr, py::int_(255), py::int_(0)).attr("astype")(np.attr("uint8"));
      ArrayImage img = ToView(u8, what, {PixelType::kU8}, false);
      return img;
    }
  }
  return ToView(obj, what, {PixelType::kU8}, false);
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
    } catch (const Error& e) {
      // Any other segstereo error is still a user-facing problem, not a crash.
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
}

}  // namespace segstereo::py_bind
