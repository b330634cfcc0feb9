// numpy <-> segstereo image conversion shared by every bindings file.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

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
// Input images: uint8/uint16, 1/3/4 channels, non-empty.
ArrayImage ToInputImage(const py::handle& obj, const char* what);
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

#pragma GCC visibility pop

}  // namespace segstereo::py_bind
