// numpy <-> segstereo image conversion shared by every bindings file.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "segstereo/errors.hpp"
#include "segstereo/image.hpp"

namespace segstereo::py_bind {

namespace py = pybind11;

// pybind11 builds modules with hidden visibility; match it for types holding py objects.
#pragma GCC visibility push(hidden)

// A numpy array viewed as an ImageView. Holds a reference to the array (or to
// a contiguous copy when needed), so the view stays valid while this lives.
// No copy for C-contiguous input or for rows of any stride (negative too, e.g.
// a vertically flipped view) whose pixels are contiguous within the row. One
// copy when the pixels within a row are not contiguous (a horizontally flipped
// or channel-sliced view, a transpose), when rows overlap (a broadcast array
// with row stride 0), when the data is not aligned for its type, or when the
// byte order is not native.
struct ArrayImage {
  py::array array;  // keeps the memory alive
  ImageView view;
};

// Accepts a 2-D (H, W) or 3-D (H, W, C) array of uint8/uint16 (plus int32 and
// float32 when allow_float). Throws TypeError (TypeMismatch) for another
// object, rank or dtype and ValueError (InvalidArgument) for an empty array;
// messages name `what` and say what is allowed.
ArrayImage ToImageView(const py::handle& obj, const char* what, bool allow_float = false);
// Input images: uint8/uint16, 1/3/4 channels, non-empty; or float
// (float16/32/64) with every sample finite in [0, 1], as its uint16 copy
// (FloatToU16; ValueError naming the first bad sample).
ArrayImage ToInputImage(const py::handle& obj, const char* what);
// Both views of a pair, refusing a float array beside an integer one
// (ValueError naming both dtypes) before the float one becomes uint16.
std::pair<ArrayImage, ArrayImage> ToInputPair(const py::handle& left, const py::handle& right, const char* what_left,
                                              const char* what_right);
// float32 (H, W) or (H, W, C) with C in `channels` (e.g. {1, 3}).
ArrayImage ToFloatImage(const py::handle& obj, const char* what, const std::vector<int>& channels);
// A disparity map: float32 (H, W) (or (H, W, 1)).
ArrayImage ToDisparity(const py::handle& obj, const char* what);
// A mask: uint8 (H, W) used as is (255 = in the mask), or bool (H, W)
// converted to uint8 0/255 (one copy).
ArrayImage ToMask(const py::handle& obj, const char* what);

// Moves an Image into a numpy array without copying: (H, W) when it has one
// channel, (H, W, C) otherwise.
template <class T>
py::array_t<T> ToNumpy(Image<T>&& image) {
  const py::ssize_t h = image.height(), w = image.width(), c = image.channels();
  auto* samples = new typename Image<T>::Storage(image.Release());
  py::capsule owner(samples, [](void* p) { delete static_cast<typename Image<T>::Storage*>(p); });
  if (c == 1)
    return py::array_t<T>({h, w}, {static_cast<py::ssize_t>(sizeof(T)) * w, static_cast<py::ssize_t>(sizeof(T))},
                          samples->data(), owner);
  return py::array_t<T>({h, w, c},
                        {static_cast<py::ssize_t>(sizeof(T)) * w * c, static_cast<py::ssize_t>(sizeof(T)) * c,
                         static_cast<py::ssize_t>(sizeof(T))},
                        samples->data(), owner);
}

// Converts segstereo exceptions to ValueError / TypeError / OSError.
void RegisterExceptions(py::module_& m);

// ---------------------------------------------------------------------------
// Option fields with strict setters. pybind11's own conversion would take
// lr_check=0.5 as true, sampled_rows=True as 1 and (for an int field) a
// numpy float32 truncated; an options struct takes none of these.

// numpy's bool (numpy.bool, numpy 1: numpy.bool_) is no subclass of Python's.
inline bool IsBoolLike(const py::handle& v) {
  const char* type = Py_TYPE(v.ptr())->tp_name;
  return PyBool_Check(v.ptr()) || std::strcmp(type, "numpy.bool") == 0 || std::strcmp(type, "numpy.bool_") == 0;
}

// A Python value for the field `what` ("MatcherOptions.threads"): a bool
// field takes True/False (numpy bools too), an integer field an int (numpy
// integers too) but no bool or float, a floating-point field a real number
// but no bool. TypeError otherwise; ValueError (InvalidArgument) for an int
// the field cannot hold.
template <class T>
T StrictOption(const py::handle& v, const std::string& what) {
  auto got = [&] {
    return std::string(py::str(py::type::handle_of(v).attr("__name__"))) + " (" + std::string(py::repr(v)) + ")";
  };
  py::detail::make_caster<T> caster;
  if constexpr (std::is_same_v<T, bool>) {
    if (!IsBoolLike(v) || !caster.load(v, false)) throw py::type_error(what + " must be a bool, got " + got());
  } else if constexpr (std::is_integral_v<T>) {
    if (IsBoolLike(v) || !(PyLong_Check(v.ptr()) || PyIndex_Check(v.ptr())))
      throw py::type_error(what + " must be an int, got " + got());
    if (!caster.load(v, false))
      throw InvalidArgument(what + " = " + std::string(py::repr(v)) + " is out of range; allowed: [" +
                            std::to_string(std::numeric_limits<T>::min()) + ", " +
                            std::to_string(std::numeric_limits<T>::max()) + "]");
  } else {
    static_assert(std::is_floating_point_v<T>);
    if (IsBoolLike(v) || !caster.load(v, true)) throw py::type_error(what + " must be a real number, got " + got());
  }
  return py::detail::cast_op<T>(std::move(caster));
}

// py::class_ for an options struct: field() binds a data member like
// def_readwrite, with StrictOption's setter for bool and number fields
// (others, such as nested structs, strings and enums, as def_readwrite).
template <class T>
class OptionsClass : public py::class_<T> {
 public:
  using py::class_<T>::class_;

  template <class C, class D, class... Extra>
  OptionsClass& field(const char* name, D C::*member, const Extra&... extra) {
    if constexpr (std::is_arithmetic_v<D>) {
      const std::string what = std::string(py::str(this->attr("__name__"))) + "." + name;
      this->def_property(
          name, [member](const T& o) { return o.*member; },
          [member, what](T& o, const py::handle& v) { o.*member = StrictOption<D>(v, what); }, extra...);
    } else {
      this->def_readwrite(name, member, extra...);
    }
    return *this;
  }
  // def() as py::class_'s, returning this type so that field() chains after it.
  template <class... Args>
  OptionsClass& def(Args&&... args) {
    py::class_<T>::def(std::forward<Args>(args)...);
    return *this;
  }
};

#pragma GCC visibility pop

}  // namespace segstereo::py_bind
